#include <gtest/gtest.h>

#include <cmath>

#include "rotorsweep/error.hpp"
#include "rotorsweep/params.hpp"
#include "rotorsweep/sweep.hpp"

namespace rs = rotorsweep;

TEST(params, paper_preset_is_the_reference_case) {
  const auto p = rs::resolve(rs::preset("paper"));
  EXPECT_EQ(p.m, 1.0);
  EXPECT_EQ(p.k, 100.0);
  EXPECT_EQ(p.k1, 15000.0);
  EXPECT_EQ(p.mu, 0.1);
  EXPECT_EQ(p.L, 0.1);
  EXPECT_EQ(p.R, 0.11);
  EXPECT_EQ(p.c, 2.0);
  EXPECT_EQ(p.y0, 0.0100001);
  EXPECT_EQ(p.blades, 3);
  EXPECT_EQ(p.contact, rs::contact_law::linear);
  EXPECT_DOUBLE_EQ(p.omega_n(), 10.0);
  EXPECT_EQ(rs::resolve(rs::preset("paper-exp")).contact, rs::contact_law::exp);
  EXPECT_THROW(rs::preset("nope"), rs::input_error);
}

TEST(params, derived_names_stay_pinned_until_their_base_is_set) {
  rs::param_set ps = rs::preset("paper");
  rs::set_param(ps, "xi", 0.2);
  rs::set_param(ps, "k", 400);
  EXPECT_DOUBLE_EQ(rs::resolve(ps).c, 0.2 * 2 * std::sqrt(400.0));
  rs::set_param(ps, "c", 3);
  EXPECT_DOUBLE_EQ(rs::resolve(ps).c, 3.0);
  rs::set_param(ps, "k1_over_k", 39);
  EXPECT_DOUBLE_EQ(rs::resolve(ps).k1, 39 * 400.0);
  rs::set_param(ps, "delta", 0.02);
  rs::set_param(ps, "L", 0.2);
  EXPECT_DOUBLE_EQ(rs::resolve(ps).R, 0.22);
  EXPECT_DOUBLE_EQ(rs::get_param(rs::resolve(ps), "delta"), 0.02);
}

TEST(params, text_assignments_and_errors) {
  rs::param_set ps = rs::preset("paper");
  rs::apply_assignment(ps, "contact=exp0");
  rs::apply_assignment(ps, "blades=4");
  rs::apply_assignment(ps, "mu=0.25");
  const auto p = rs::resolve(ps);
  EXPECT_EQ(p.contact, rs::contact_law::exp0);
  EXPECT_EQ(p.blades, 4);
  EXPECT_EQ(p.mu, 0.25);
  EXPECT_THROW(rs::apply_assignment(ps, "bogus=1"), rs::input_error);
  EXPECT_THROW(rs::apply_assignment(ps, "mu=nan"), rs::input_error);
  EXPECT_THROW(rs::apply_assignment(ps, "mu=abc"), rs::input_error);
  EXPECT_THROW(rs::apply_assignment(ps, "mu"), rs::input_error);
  EXPECT_THROW(rs::apply_assignment(ps, "contact=soft"), rs::input_error);
  EXPECT_THROW(rs::apply_assignment(ps, "blades=0"), rs::input_error);
}

TEST(params, validation_rejects_impossible_rotors) {
  auto bad = [](const char* a) {
    rs::param_set ps = rs::preset("paper");
    rs::apply_assignment(ps, a);
    EXPECT_THROW(rs::validate(rs::resolve(ps)), rs::input_error) << a;
  };
  bad("m=0");
  bad("m=-1");
  bad("R=0.1");
  bad("R=0.05");
  bad("delta=0");
  bad("omega=0");
  bad("k=0");
  bad("L=0");
  bad("mu=-0.1");
  EXPECT_NO_THROW(rs::validate(rs::resolve(rs::preset("paper"))));
}

TEST(sweep, axis_parsing_and_inclusive_values) {
  const auto a = rs::parse_axis("omega=0.2:1.0:5");
  EXPECT_EQ(a.name, "omega");
  const auto v = a.values();
  ASSERT_EQ(v.size(), 5u);
  EXPECT_EQ(v.front(), 0.2);
  EXPECT_EQ(v.back(), 1.0);
  EXPECT_DOUBLE_EQ(v[2], 0.6);
  EXPECT_EQ(rs::parse_axis("y0=0.01:0.02:1").values(), std::vector<double>{0.01});
  EXPECT_THROW(rs::parse_axis("omega=0.2:1.0:0"), rs::input_error);
  EXPECT_THROW(rs::parse_axis("omega=0.2:1.0"), rs::input_error);
  EXPECT_THROW(rs::parse_axis("omega=0.2:nan:4"), rs::input_error);
  EXPECT_THROW(rs::parse_axis("speed=0.2:1:4"), rs::input_error);
  EXPECT_THROW(rs::parse_axis("contact=1:2:3"), rs::input_error);
  EXPECT_THROW(rs::parse_axis("omega 0.2:1:4"), rs::input_error);
}

TEST(sweep, samples_resolve_derived_names_and_validate_each) {
  rs::param_set ps = rs::preset("paper");
  const auto s = rs::sample_params(ps, rs::parse_axis("k1_over_k=10:100:3"));
  EXPECT_DOUBLE_EQ(s[1].k1, 55 * 100.0);
  EXPECT_THROW(rs::sample_params(ps, rs::parse_axis("R=0.2:0.05:4")), rs::input_error);
}

TEST(input_error, the_library_names_fields_and_the_cli_spells_them_as_flags) {
  std::string message = rs::field("steps_per_rev");
  message += " must be in 4..16777216; see ";
  message += rs::field("period_tol");
  const rs::input_error e(message);
  EXPECT_STREQ(e.what(), "steps_per_rev must be in 4..16777216; see period_tol");
  EXPECT_EQ(e.with_flags(), "--steps-per-rev must be in 4..16777216; see --period-tol");
  // A message without fields reads the same either way, underscores and all.
  const rs::input_error plain("file my_map.json: bad");
  EXPECT_EQ(plain.with_flags(), std::string(plain.what()));
}

TEST(axis, one_value_is_bit_for_bit_the_same_as_all_values) {
  for (const char* text : {"omega=0.1:1:1000", "y0=0.0100000048:0.0100002:7", "c=2:2.0000000000000004:2",
                           "omega=0.62:0.62:1", "k1_over_k=200:10:33"}) {
    const auto a = rs::parse_axis(text);
    const auto all = a.values();
    for (std::int64_t i = 0; i < a.count; ++i) EXPECT_EQ(a.value(i), all[std::size_t(i)]) << text << " " << i;
  }
}
