// A backend wrapped so that its calls carry few lane-steps and few lanes: the drivers then
// cut passes into short calls and work into small batches, which must change no byte.
#pragma once

#include <memory>
#include <string>

#include "rotorsweep/backend.hpp"

namespace rotorsweep::testing {

// Another backend whose calls carry at most `lane_steps` lane-steps and `lanes` lanes: the
// drivers then cut passes into calls of a few revolutions and maps into small batches.
class cut_backend : public rotorsweep::backend {
 public:
  cut_backend(std::unique_ptr<rotorsweep::backend> inner, double lane_steps, std::size_t lanes)
      : inner_(std::move(inner)), lane_steps_(lane_steps), lanes_(lanes) {}
  std::string name() const override { return inner_->name(); }
  std::string instruction_set() const override { return inner_->instruction_set(); }
  int threads() const override { return inner_->threads(); }
  void advance(rotorsweep::ensemble<double>& e, const rotorsweep::trig_table<double>& t,
               const rotorsweep::advance_request& r) override {
    inner_->advance(e, t, r);
  }
  void advance(rotorsweep::ensemble<float>& e, const rotorsweep::trig_table<float>& t,
               const rotorsweep::advance_request& r) override {
    inner_->advance(e, t, r);
  }
  std::size_t preferred_lanes() const override { return lanes_; }
  double lane_steps_per_call() const override { return lane_steps_; }
  std::int64_t max_table_values() const override { return inner_->max_table_values(); }

 private:
  std::unique_ptr<rotorsweep::backend> inner_;
  double lane_steps_;
  std::size_t lanes_;
};

}  // namespace rotorsweep::testing
