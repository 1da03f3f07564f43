#include "range_run.hpp"

namespace rotorsweep::cuda {

namespace {

template <class T>
class range_runner {
 public:
  range_runner(gpu_state& g, ensemble<T>& e, const trig_table<T>& t, const advance_request& req,
               const gpu_launch_options& opts, std::size_t begin, std::size_t end)
      : g_(g), e_(e), t_(t), req_(req), begin_(begin), n_(end - begin) {
    auto& b0 = g.slots[0].buffers(static_cast<T*>(nullptr));
    auto& b1 = g.slots[1].buffers(static_cast<T*>(nullptr));
    const int S = e.sections;
    std::size_t chunk = n_;
    if (opts.chunk_lanes > 0) chunk = std::min(chunk, opts.chunk_lanes);
    if (b0.lanes < chunk || b0.sections != S) {
      // What fits in 80 % of the free memory plus what this GPU's buffers already hold.
      std::size_t free_b = 0, total_b = 0;
      check(cudaMemGetInfo(&free_b, &total_b), "cudaMemGetInfo");
      const double held = double(b0.lanes * b0.bytes_per_lane(b0.sections)) +
                          double(b1.lanes * b1.bytes_per_lane(b1.sections));
      const auto fit =
          static_cast<std::size_t>(0.8 * (double(free_b) + held)) / device_buffers<T>::bytes_per_lane(S);
      chunk = chunk_for_memory(chunk, fit);
      b0.release();  // room for the new layout
      b1.release();
    }
    plan_ = plan_launches(n_, chunk, g.wave_threads, req.lyapunov, req.revs, opts);
    b0.ensure(chunk, S, t.data.size());
    if (!plan_.single) b1.ensure(chunk, S, t.data.size());
    for (int k = 0; k < (plan_.single ? 1 : 2); ++k)
      check(cudaMemcpyAsync(g.slots[k].buffers(static_cast<T*>(nullptr)).table, t.data.data(),
                            sizeof(T) * t.data.size(), cudaMemcpyHostToDevice, g.slots[k].stream),
            "cudaMemcpyAsync(table)");
    // Other streams' pieces read the table that the first slot uploads.
    if (plan_.pieced) check(cudaStreamSynchronize(g.slots[0].stream), "cudaStreamSynchronize");
    // Coefficients stay on the device between calls while the ensemble keeps the tag this
    // GPU gave it and the same lanes are in the buffer (a single chunk).
    coeffs_there_ =
        plan_.single && b0.coeff_tag == e.coeff_version && b0.coeff_first == begin && b0.coeff_lanes == n_;
    k0_ = std::max(req.first_rev, req.transient) - req.transient;
    k1_ = std::min(req.first_rev + req.revs, req.transient + S) - req.transient;
    if (plan_.own_streams) make_piece_streams();
  }

  double run() {
    const std::size_t parts = plan_.parts;
    if (plan_.own_streams) {
      // Every piece queued on its own stream before any is collected, then collected in
      // order: the first pieces, ahead in priority, are copied back while the rest run.
      for (std::size_t i = 0; i < parts; ++i) launch(static_cast<int>(i), i);
      for (std::size_t i = 0; i < parts; ++i) add(collect(static_cast<int>(i), i));
    } else {
      // Part i runs in slot i % 2; part i - 1 is collected once part i is queued behind it.
      for (std::size_t i = 0; i < parts; ++i) {
        launch(static_cast<int>(i % 2), i);
        if (i > 0) add(collect(static_cast<int>((i - 1) % 2), i - 1));
      }
      add(collect(static_cast<int>((parts - 1) % 2), parts - 1));
    }
    auto& b0 = buffers(0);
    if (plan_.single) {
      b0.coeff_first = begin_;
      b0.coeff_lanes = n_;
      b0.coeff_tag = e_.coeff_version;
    } else {
      b0.coeff_tag = 0;
    }
    return kernel_s_;
  }

 private:
  device_buffers<T>& buffers(int k) {
    return plan_.pieced ? g_.slots[0].buffers(static_cast<T*>(nullptr))
                        : g_.slots[k].buffers(static_cast<T*>(nullptr));
  }
  const lane_stream& stream(int k) const {
    return plan_.own_streams ? g_.piece_streams[static_cast<std::size_t>(k)] : g_.slots[k];
  }
  // Every piece at its own lanes of slot 0's buffer, every chunk at the start of its slot's.
  std::size_t offset_of(std::size_t c) const { return plan_.pieced ? c - begin_ : 0; }

  void make_piece_streams() {
    if (g_.piece_streams.size() == plan_.parts) return;
    // Made for this many pieces: the priorities depend on it. The last call's work is done.
    for (auto& ps : g_.piece_streams) check(ps.release(), "cudaStreamDestroy");
    g_.piece_streams.clear();
    int least = 0, greatest = 0;
    check(cudaDeviceGetStreamPriorityRange(&least, &greatest), "cudaDeviceGetStreamPriorityRange");
    while (g_.piece_streams.size() < plan_.parts) {
      lane_stream ps;
      // Lower numbers are higher priorities.
      ps.create(std::min(least, greatest + piece_rank(g_.piece_streams.size(), plan_.parts)));
      g_.piece_streams.push_back(ps);
    }
  }

  // The kernels' view of part i's lanes in buffer b at lane offset o.
  device_lanes<T> view(device_buffers<T>& b, std::size_t o, std::size_t m) {
    device_lanes<T> d{};
    for_each_value_field(e_, d.soa, [&](int row, std::vector<T>&, T*& dev, field_use, int) {
      dev = b.values + std::size_t(row) * b.lanes + o;
    });
    for_each_count_field(e_, d.soa, d.out, [&](int row, std::vector<double>&, double*& dev, field_use, int) {
      dev = b.counts + std::size_t(row) * b.lanes + o;
    });
    d.out.sections = b.sections_data + o * 4 * e_.sections;
    d.out.flag = b.flag + o;
    d.out.sections_per_lane = e_.sections;
    d.out.steps_per_rev = t_.steps_per_rev;
    d.out.first_rev = req_.first_rev;
    d.out.transient = req_.transient;
    d.lanes = static_cast<long long>(m);
    return d;
  }

  // Part i of the call in stream k's buffer: its first lane c, its m lanes, its offset o in
  // the buffer, and the kernels' view of them.
  struct part_ref {
    std::size_t c, m, o;
    device_buffers<T>& b;
    const lane_stream& sl;
    device_lanes<T> d;
  };
  part_ref part(int k, std::size_t i) {
    const std::size_t c = begin_ + plan_.part_begin(i), m = plan_.part_size(i);
    auto& b = buffers(k);
    const std::size_t o = offset_of(c);
    return {c, m, o, b, stream(k), view(b, o, m)};
  }

  // The fields that move in this mode between the host and part p's buffer, on its stream:
  // up, the coefficients too unless they are on the device already; down, never them.
  void transfer(part_ref& p, bool up) {
    const cudaStream_t st = p.sl.stream;
    const auto kind = up ? cudaMemcpyHostToDevice : cudaMemcpyDeviceToHost;
    auto copy = [&](auto* host, auto* dev, std::size_t bytes) {
      check(up ? cudaMemcpyAsync(dev, host, bytes, kind, st) : cudaMemcpyAsync(host, dev, bytes, kind, st),
            up ? "cudaMemcpyAsync(up)" : "cudaMemcpyAsync(down)");
    };
    for_each_value_field(e_, p.d.soa, [&](int, std::vector<T>& host, T* dev, field_use use, int index) {
      if (!field_moves(use, index, req_.lyapunov)) return;
      if (use == field_use::coefficient && (!up || coeffs_there_)) return;
      copy(host.data() + p.c, dev, sizeof(T) * p.m);
    });
    for_each_count_field(e_, p.d.soa, p.d.out,
                         [&](int, std::vector<double>& host, double* dev, field_use use, int index) {
                           if (field_moves(use, index, req_.lyapunov))
                             copy(host.data() + p.c, dev, sizeof(double) * p.m);
                         });
    copy(e_.flag.data() + p.c, p.d.out.flag, p.m);
  }

  // Uploads part i into stream k's buffer and launches its kernels, all on the stream.
  void launch(int k, std::size_t i) {
    part_ref p = part(k, i);
    const cudaStream_t st = p.sl.stream;
    transfer(p, true);
    if (plan_.pieced && p.c == begin_) check(cudaEventRecord(g_.first, st), "cudaEventRecord");
    check(cudaEventRecord(p.sl.start, st), "cudaEventRecord");
    kernel_launch<T> kl{st,
                        p.b.table,
                        e_.law,
                        e_.blades,
                        t_.steps_per_rev,
                        0,
                        static_cast<T>(req_.eps),
                        p.m,
                        e_.stepping == kernels::contact_steps::split,
                        e_.model};
    // At least one launch: a call of no revolutions still goes through its kernel.
    int r0 = 0;
    do {
      kl.revs = std::min(plan_.launch_revs, req_.revs - r0);
      p.d.out.first_rev = req_.first_rev + r0;
      launch_kernels(req_.lyapunov, p.d, kl);
      check(cudaGetLastError(), "kernel launch");
      r0 += plan_.launch_revs;
    } while (r0 < req_.revs);
    check(cudaEventRecord(p.sl.stop, st), "cudaEventRecord");
  }

  // Copies part i back from stream k and waits for it; returns its kernel seconds, for a
  // piece those from the first piece's kernel to the end of its own.
  double collect(int k, std::size_t i) {
    part_ref p = part(k, i);
    const cudaStream_t st = p.sl.stream;
    transfer(p, false);
    if (k1_ > k0_) {
      // Only the sections this call wrote; the pitch is a lane's whole section block.
      const int S = e_.sections;
      const std::size_t pitch = sizeof(T) * 4 * S;
      check(cudaMemcpy2DAsync(e_.section_data.data() + (p.c * S + k0_) * 4, pitch,
                              p.b.sections_data + (p.o * S + k0_) * 4, pitch, sizeof(T) * 4 * (k1_ - k0_),
                              p.m, cudaMemcpyDeviceToHost, st),
            "cudaMemcpy2DAsync(sections)");
    }
    check(cudaStreamSynchronize(st), "cudaStreamSynchronize");
    float ms = 0;
    check(cudaEventElapsedTime(&ms, plan_.pieced ? g_.first : p.sl.start, p.sl.stop), "cudaEventElapsedTime");
    return ms * 1e-3;
  }

  // Chunks' kernel seconds add up; pieces' overlap, so the last counts.
  void add(double s) { kernel_s_ = plan_.pieced ? std::max(kernel_s_, s) : kernel_s_ + s; }

  gpu_state& g_;
  ensemble<T>& e_;
  const trig_table<T>& t_;
  const advance_request& req_;
  std::size_t begin_, n_;
  launch_plan plan_;
  bool coeffs_there_ = false;
  int k0_ = 0, k1_ = 0;
  double kernel_s_ = 0;
};

}  // namespace

template <class T>
double run_range(gpu_state& g, ensemble<T>& e, const trig_table<T>& t, const advance_request& req,
                 const gpu_launch_options& opts, std::size_t begin, std::size_t end) {
  check(cudaSetDevice(g.device), "cudaSetDevice");
  return range_runner<T>(g, e, t, req, opts, begin, end).run();
}

template double run_range<double>(gpu_state&, ensemble<double>&, const trig_table<double>&,
                                  const advance_request&, const gpu_launch_options&, std::size_t,
                                  std::size_t);
template double run_range<float>(gpu_state&, ensemble<float>&, const trig_table<float>&,
                                 const advance_request&, const gpu_launch_options&, std::size_t, std::size_t);

}  // namespace rotorsweep::cuda
