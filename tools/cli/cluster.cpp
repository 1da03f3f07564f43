#include "cluster.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#ifdef ROTORSWEEP_HAVE_MPI
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <vector>
#endif

namespace rotorsweep::cli {

namespace {

cluster_info& info() {
  static cluster_info c;
  return c;
}

// Launched by mpirun (Open MPI, MPICH) or srun: a singleton run never initialises MPI.
bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace

const cluster_info& cluster() { return info(); }

#ifndef ROTORSWEEP_HAVE_MPI

cluster_session::cluster_session() {
  if (launched_by_mpi() && std::getenv("OMPI_COMM_WORLD_SIZE") &&
      std::atoi(std::getenv("OMPI_COMM_WORLD_SIZE")) > 1)
    throw std::runtime_error(
        "launched by mpirun, but this rotorsweep was built without MPI "
        "(configure with -DROTORSWEEP_ENABLE_MPI=ON)");
}
cluster_session::~cluster_session() = default;
std::string mpi_description() {
  return "MPI: not in this build (none was found when it was configured; docs/cluster.md says how)";
}
int agree_to_start(int status) { return status; }
void abort_job(int status) { std::exit(status); }
std::unique_ptr<tile_share> make_tile_share(const std::string&, const std::atomic<bool>*,
                                            const std::string&) {
  return nullptr;
}

#else

namespace {

bool mpi_on = false;
constexpr int tag_request = 1, tag_assign = 2, tag_text = 3;
enum : int { ask = 0, leaving = 1, failing = 2 };

// Rank 0: the tiles left, handed out from the front; its server thread answers the other
// ranks (the only thread that calls MPI while it runs: MPI_THREAD_SERIALIZED).
class coordinator final : public tile_share {
 public:
  coordinator(std::string dir, const std::atomic<bool>* stop, std::string unit)
      : dir_(std::move(dir)), stop_(stop), unit_(std::move(unit)) {}
  ~coordinator() override { leave(); }

  unit_claims claims() override {
    unit_claims c;
    c.announce = [this](const std::vector<int>& pending, const std::vector<std::size_t>& lanes) {
      std::lock_guard<std::mutex> g(m_);
      queue_.assign(pending.begin(), pending.end());
      for (std::size_t i = 0; i < pending.size(); ++i) lanes_[pending[i]] = lanes[i], left_ += lanes[i];
      started_ = true;
      server_ = std::thread([this] { serve(); });
    };
    c.claim = [this](std::size_t want) {
      std::lock_guard<std::mutex> g(m_);
      return take(want, 0);
    };
    c.saved_elsewhere = [this] {
      std::lock_guard<std::mutex> g(m_);
      std::vector<int> out;
      out.swap(saved_);
      return out;
    };
    c.wait_saved = [this] {
      join();
      if (!failure_.empty()) throw std::runtime_error(failure_);
      for (const auto& [tile, rank] : owner_) {
        char name[48];
        std::snprintf(name, sizeof name, "%s_%06d.bin", unit_.c_str(), tile);
        const auto path = std::filesystem::path(dir_) / (unit_ + "s") / name;
        if (rank != 0 && !std::filesystem::exists(path))
          throw std::runtime_error(unit_ + " " + std::to_string(tile) + ", saved by rank " +
                                   std::to_string(rank) + ", is not in " + dir_ +
                                   ": an MPI run needs --out on a file system that every rank shares");
      }
    };
    return c;
  }

  // The others get no more tiles, finish what they hold and leave; where rank 0 never
  // announced tiles (a finished map, an error) they are answered here.
  void leave() override {
    bool serve_here = false;
    {
      std::lock_guard<std::mutex> g(m_);
      closing_ = true;
      serve_here = !started_;
      started_ = true;
    }
    if (serve_here) serve();
    join();
  }
  void fail(const std::string&) override {}
  std::string balance() const override {
    std::vector<int> count(std::size_t(info().size), 0);
    for (const auto& [tile, rank] : owner_) ++count[std::size_t(rank)];
    std::string out;
    for (std::size_t r = 0; r < count.size(); ++r)
      out += (r ? " " : "") + std::to_string(r) + ":" + std::to_string(count[r]);
    return out;
  }

 private:
  // Consecutive tiles from the front of the queue, about `want` lanes but no more than a
  // share of what is left, so that the ranks finish together.
  std::vector<int> take(std::size_t want, int rank) {
    std::vector<int> out;
    if (closing_ || !failure_.empty() || (stop_ && stop_->load()) || queue_.empty()) return out;
    const std::size_t cap = std::max<std::size_t>(1, std::min(want, left_ / (2 * std::size_t(info().size))));
    std::size_t lanes = 0;
    while (!queue_.empty() &&
           (out.empty() || (queue_.front() == out.back() + 1 && lanes + lanes_[queue_.front()] <= cap))) {
      const int t = queue_.front();
      queue_.pop_front();
      out.push_back(t);
      lanes += lanes_[t];
      left_ -= lanes_[t];
      owner_.push_back({t, rank});
    }
    return out;
  }

  void serve() {
    int active = info().size - 1;
    while (active > 0) {
      MPI_Status st;
      // Polled, not a blocking probe: Open MPI's blocking calls spin, and this thread shares
      // rank 0's cores with its integration. A request waits at most a millisecond.
      int arrived = 0;
      MPI_Iprobe(MPI_ANY_SOURCE, tag_request, MPI_COMM_WORLD, &arrived, &st);
      if (!arrived) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      int n = 0;
      MPI_Get_count(&st, MPI_INT, &n);
      std::vector<int> msg(static_cast<std::size_t>(std::max(n, 2)));
      MPI_Recv(msg.data(), n, MPI_INT, st.MPI_SOURCE, tag_request, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (msg[0] == failing) {
        MPI_Probe(st.MPI_SOURCE, tag_text, MPI_COMM_WORLD, &st);
        int len = 0;
        MPI_Get_count(&st, MPI_CHAR, &len);
        std::string text(std::size_t(len), '\0');
        MPI_Recv(text.data(), len, MPI_CHAR, st.MPI_SOURCE, tag_text, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        std::lock_guard<std::mutex> g(m_);
        if (failure_.empty()) failure_ = "rank " + std::to_string(st.MPI_SOURCE) + " failed: " + text;
        --active;
        continue;
      }
      if (msg[0] == leaving) {
        --active;
        continue;
      }
      std::vector<int> tiles;
      {
        // Asking again, a rank has saved what it was given last.
        std::lock_guard<std::mutex> g(m_);
        auto& held = held_[st.MPI_SOURCE];
        saved_.insert(saved_.end(), held.begin(), held.end());
        tiles = take(std::size_t(msg[1]), st.MPI_SOURCE);
        held = tiles;
      }
      MPI_Send(tiles.data(), int(tiles.size()), MPI_INT, st.MPI_SOURCE, tag_assign, MPI_COMM_WORLD);
      if (tiles.empty()) --active;
    }
  }

  void join() {
    if (server_.joinable()) server_.join();
  }

  std::string dir_;
  const std::atomic<bool>* stop_;
  std::string unit_;
  std::mutex m_;
  std::deque<int> queue_;
  std::vector<std::pair<int, int> > owner_;          // tile, rank
  std::unordered_map<int, std::vector<int> > held_;  // a rank's last tiles, not known saved
  std::vector<int> saved_;                           // saved by other ranks, not yet reported
  std::unordered_map<int, std::size_t> lanes_;
  std::size_t left_ = 0;
  bool closing_ = false, started_ = false;
  std::string failure_;
  std::thread server_;
};

// Another rank: asks rank 0 for tiles until it gets none.
class worker final : public tile_share {
 public:
  unit_claims claims() override {
    unit_claims c;
    c.claim = [this](std::size_t want) {
      const int msg[2] = {ask, int(std::min<std::size_t>(want, 1u << 30))};
      MPI_Send(msg, 2, MPI_INT, 0, tag_request, MPI_COMM_WORLD);
      MPI_Status st;
      MPI_Probe(0, tag_assign, MPI_COMM_WORLD, &st);
      int n = 0;
      MPI_Get_count(&st, MPI_INT, &n);
      std::vector<int> tiles(static_cast<std::size_t>(n));
      MPI_Recv(tiles.data(), n, MPI_INT, 0, tag_assign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (tiles.empty()) gone_ = true;
      return tiles;
    };
    return c;
  }
  void leave() override {
    if (gone_) return;
    gone_ = true;
    const int msg[2] = {leaving, 0};
    MPI_Send(msg, 2, MPI_INT, 0, tag_request, MPI_COMM_WORLD);
  }
  void fail(const std::string& message) override {
    if (gone_) return;
    gone_ = true;
    const int msg[2] = {failing, 0};
    MPI_Send(msg, 2, MPI_INT, 0, tag_request, MPI_COMM_WORLD);
    MPI_Send(message.data(), int(message.size()), MPI_CHAR, 0, tag_text, MPI_COMM_WORLD);
  }

 private:
  bool gone_ = false;
};

}  // namespace

cluster_session::cluster_session() {
  if (!launched_by_mpi()) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw std::runtime_error("the MPI library does not allow threads to take turns (MPI_THREAD_SERIALIZED)");
  }
  mpi_on = true;
  auto& c = info();
  MPI_Comm_rank(MPI_COMM_WORLD, &c.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &c.size);
  MPI_Comm local;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, c.rank, MPI_INFO_NULL, &local);
  MPI_Comm_rank(local, &c.local_rank);
  MPI_Comm_size(local, &c.local_size);
  MPI_Comm_free(&local);
  char name[MPI_MAX_PROCESSOR_NAME] = {};
  int len = 0;
  MPI_Get_processor_name(name, &len);
  c.host = name;
}

cluster_session::~cluster_session() {
  if (mpi_on) MPI_Finalize();
}

std::string mpi_description() {
  char version[MPI_MAX_LIBRARY_VERSION_STRING] = {};
  int len = 0;
  MPI_Get_library_version(version, &len);
  std::string v(version, std::size_t(len));
  v = v.substr(0, v.find_first_of(",\n"));
  return "MPI: yes, " + v + " (mpirun -np R rotorsweep map ...: the ranks share the tiles)";
}

int agree_to_start(int status) {
  if (!mpi_on) return status;
  int all = 0;
  MPI_Allreduce(&status, &all, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return all;
}

void abort_job(int status) {
  if (mpi_on) MPI_Abort(MPI_COMM_WORLD, status);
  std::exit(status);
}

std::unique_ptr<tile_share> make_tile_share(const std::string& dir, const std::atomic<bool>* stop,
                                            const std::string& unit) {
  if (!info().active()) return nullptr;
  if (info().rank == 0) return std::make_unique<coordinator>(dir, stop, unit);
  return std::make_unique<worker>();
}

#endif

}  // namespace rotorsweep::cli
