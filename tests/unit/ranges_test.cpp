// The range analysis (Ir::range, the range column of ops.def): sampled values
// of every node never fall outside its range, on every example and on random
// trees, in float and in double; the checker rejects what is certainly beyond
// float (E0511); guards appear only where a range reaches zero.
#include <gtest/gtest.h>

#include <cfloat>
#include <random>

#include "interp.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

// Every node of the arena as a result, so one pass gives each node's value.
struct AllNodes {
  std::vector<NodeId> ids;
  Tape tape;
  explicit AllNodes(const Ir& ir) {
    for (NodeId i = 0; i < ir.size(); ++i) ids.push_back(i);
    tape = make_tape(ir, ids);
  }
};

// Evaluates every node at each point (params and time given) in T and counts
// values outside their node's range; fills `first` with the first escape.
template <class T>
size_t escapes(const Ir& ir, const std::vector<double>& params, double time, const std::vector<std::array<double, 3>>& pts,
               std::string& first) {
  AllNodes all(ir);
  Evaluator<T> ev(all.tape);
  ev.set_time(time);
  for (size_t i = 0; i < params.size(); ++i) ev.set_param(i, params[i]);
  std::vector<std::vector<T>> out(all.ids.size(), std::vector<T>(pts.size()));
  std::vector<T*> outs;
  for (auto& o : out) outs.push_back(o.data());
  std::vector<T> x, y, z;
  for (auto [a, b, c] : pts) x.push_back(T(a)), y.push_back(T(b)), z.push_back(T(c));
  ev.eval_all(x.data(), y.data(), z.data(), pts.size(), outs.data());
  size_t bad = 0;
  for (size_t n = 0; n < all.ids.size(); ++n) {
    const Interval& r = ir.range(all.ids[n]);
    for (size_t k = 0; k < pts.size(); ++k) {
      double v = static_cast<double>(out[n][k]);
      if (r.contains(v)) continue;
      if (bad++ == 0)
        first = "node %" + std::to_string(n) + " (" + op_info(ir.node(all.ids[n]).op).name + ") = " + std::to_string(v) +
                " outside [" + std::to_string(r.lo) + ", " + std::to_string(r.hi) + "]" + (r.nan ? " or NaN" : "");
    }
  }
  return bad;
}

std::vector<std::array<double, 3>> sample_points(std::mt19937& rng, size_t n) {
  std::uniform_real_distribution<double> u(-8, 8), e(-30, 30);
  std::vector<std::array<double, 3>> pts;
  for (size_t i = 0; i < n; ++i) {
    if (i % 4 == 3) {  // far and tiny points too: 10^[-30, 30] with a random sign
      auto far = [&] { return std::copysign(std::pow(10.0, e(rng)), u(rng)); };
      pts.push_back({far(), far(), far()});
    } else {
      pts.push_back({u(rng), u(rng), u(rng)});
    }
  }
  pts.push_back({0, 0, 0});
  return pts;
}

TEST(Ranges, EverySampledValueOfEveryExampleIsInItsNodesRange) {
  std::mt19937 rng(9);
  for (const auto& path : files_under(source_dir() + "/examples", ".sdf")) {
    Compilation c = compile_ok(read_file(path));
    ASSERT_TRUE(c.scene) << path;
    const Scene& s = *c.scene;
    for (int trial = 0; trial < 3; ++trial) {
      std::vector<double> params;
      for (const ParamInfo& p : s.params)
        params.push_back(trial == 0 ? p.value : std::uniform_real_distribution<double>(p.lo, p.hi)(rng));
      double time = trial == 2 ? 1e6 : trial;
      auto pts = sample_points(rng, 400);
      std::string why;
      EXPECT_EQ(escapes<double>(s.ir, params, time, pts, why), 0u) << path.filename() << " double: " << why;
      EXPECT_EQ(escapes<float>(s.ir, params, time, pts, why), 0u) << path.filename() << " float: " << why;
    }
  }
}

// Random trees over every op of the table, leaves drawn from the inputs,
// a param with a range and awkward constants.
NodeId leaf(Ir& ir, std::mt19937& rng) {
  const double consts[] = {0.0, -0.0, 1.0, -2.5, 0.5, 1e-30, 3e38, -1e20, 7.0, 1e-40};
  switch (std::uniform_int_distribution<int>(0, 5)(rng)) {
    case 0: return ir.input(Op::X);
    case 1: return ir.input(Op::Y);
    case 2: return ir.input(Op::Time);
    case 3: return ir.param(0);
    default: return ir.constant(consts[std::uniform_int_distribution<int>(0, 9)(rng)]);
  }
}

TEST(Ranges, RandomTreesNeverEscapeTheirRanges) {
  std::mt19937 rng(17);
  size_t checked = 0;
  for (int tree = 0; tree < 400; ++tree) {
    Ir ir;
    ir.set_param_range(0, -3, 5);
    NodeId root = random_op_tree(ir, rng, 5, leaf);
    std::vector<NodeId> roots{root};
    Ir small = ir.compact(roots);
    std::uniform_real_distribution<double> pv(-3, 5);
    auto pts = sample_points(rng, 64);
    std::string why;
    double param = pv(rng), time = tree % 3 == 0 ? 1e9 : pv(rng);
    EXPECT_EQ(escapes<double>(small, {param}, time, pts, why), 0u) << "tree " << tree << " double: " << why << "\n"
                                                                    << dump_ir(small, roots[0], {"k"});
    EXPECT_EQ(escapes<float>(small, {param}, time, pts, why), 0u) << "tree " << tree << " float: " << why << "\n"
                                                                   << dump_ir(small, roots[0], {"k"});
    checked += small.size();
  }
  EXPECT_GT(checked, 2000u);
}

TEST(Ranges, RulesFollowThePinnedSemantics) {
  Ir ir;
  ir.set_param_range(0, 0.5, 2);
  NodeId x = ir.input(Op::X), k = ir.param(0);
  EXPECT_EQ(ir.range(k), (Interval{0.5, 2, false}));
  const Interval& s = ir.range(ir.make(Op::Sin, x));
  EXPECT_LE(s.hi, 1.0 + 1e-6);
  EXPECT_TRUE(s.nan);  // sin(inf)
  EXPECT_GE(ir.range(ir.make(Op::Length, x, x, k)).lo, 0.49);
  const Interval& rep = ir.range(ir.make(Op::Repeat, ir.make(Op::Sin, x), k));
  EXPECT_LE(rep.hi, 1.0 + 1e-6);  // half the largest period
  // min drops a NaN operand: sqrt(x) may be NaN, min(sqrt(x), k) only if k is
  NodeId sq = ir.make(Op::Sqrt, x);
  EXPECT_TRUE(ir.range(sq).nan);
  EXPECT_FALSE(ir.range(ir.make(Op::Min, sq, k)).nan);
  // a period that can be 0 lets p through
  ir.set_param_range(1, 0, 4);
  EXPECT_TRUE(std::isinf(ir.range(ir.make(Op::Repeat, x, ir.param(1))).hi));
}

TEST(Ranges, CertainlyBeyondFloatIsALocatedError) {
  for (const char* text : {"scene = min(sphere(1), 1e30 * 1e30)\n", "scene = exp(1000 + length(p))\n",
                           "scene = sphere(1) + 0.1 * fbm(p, octaves: 8, lacunarity: 1e6)\n"}) {
    Compilation c = compile(std::string("t.sdf"), text);
    EXPECT_FALSE(c.scene) << text;
    EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0511"}) << text;
  }
  // what only may overflow, or folds back into range, is fine
  for (const char* text : {"scene = sphere(1e30)\n", "scene = sphere(1) + 1e30 * 1e30 / 1e30\n",
                           "scene = exp(length(p)) - 2\n", "scene = sphere(1) * 1e38\n"}) {
    Compilation c = compile(std::string("t.sdf"), text);
    EXPECT_TRUE(c.scene) << text;
  }
}

// Guards (lm::at_least) only where the divisor's range reaches below FLT_MIN.
TEST(Ranges, GuardsAppearOnlyWhereTheyCanFire) {
  auto maxes = [](const std::string& text) {
    Compilation c = compile_ok(text);
    size_t n = 0;
    for (const Node& node : c.scene->ir.nodes())
      n += node.op == Op::Max && c.scene->ir.is_const(node.b) && c.scene->ir.const_value(node.b) == FLT_MIN;
    return n;
  };
  EXPECT_EQ(maxes("scene = smooth_union(sphere(1), box(vec3(0.5)), k: 0.2)\n"), 0u);
  EXPECT_EQ(maxes("param k = 0.2 in [0.1, 1]\nscene = smooth_union(sphere(1), box(vec3(0.5)), k: k)\n"), 0u);
  EXPECT_EQ(maxes("param k = 0.2 in [0, 1]\nscene = smooth_union(sphere(1), box(vec3(0.5)), k: k)\n"), 1u);
  // a denormal constant k: its guard folds to a constant divisor, and float
  // (which flushes k to 0) gives the hard union, not 0 / 0
  Compilation tiny = compile_ok("scene = smooth_union(sphere(1), box(vec3(0.5)), k: 1e-40)\n");
  for (double x : {0.0, 0.5, 0.75, 2.0}) {
    EXPECT_DOUBLE_EQ(eval_at(*tiny.scene, x, 0, 0, false), std::min(x - 1, std::max(x - 0.5, -0.5)));
    EXPECT_NEAR(eval_at(*tiny.scene, x, 0, 0, true), std::min(x - 1, std::max(x - 0.5, -0.5)), 1e-30);
  }
  EXPECT_EQ(maxes("scene = capsule(vec3(0), vec3(0, 1, 0), 0.2)\n"), 0u);
}

}  // namespace
}  // namespace sdf::test

namespace sdf::test {
namespace {

TEST(Ranges, DumpShowsEveryNodesRange) {
  std::string path = testing::TempDir() + "/ranges.sdf", out, err;
  write_file(path, "param k = 0.2 in [0, 1]\nscene = smooth_union(sphere(1), box(vec3(0.5)), k: k) + 0.1 * sin(p.x)\n");
  ASSERT_EQ(run_sdfc("dump " + path + " --stage ranges", &out, &err), 0) << err;
  EXPECT_NE(out.find("= param k"), std::string::npos) << out;
  EXPECT_NE(out.find("in [0, 1]"), std::string::npos) << out;  // the param
  EXPECT_NE(out.find("or NaN"), std::string::npos) << out;     // sin(inf)
  EXPECT_NE(out.find("root distance %"), std::string::npos) << out;
}

}  // namespace
}  // namespace sdf::test
