// sdfc audit hunts (render/audit.h): the climb from the largest samples
// finds difference quotients the sampling misses, the pair it reports is a
// real one, and a scene's render.lipschitz below what it found is error
// E0560 at the setting (exit 1) while a sound one passes.
#include <gtest/gtest.h>

#include <cmath>

#include "audit.h"
#include "interp.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

// A sphere with ripples along x: |grad| = |n + (2 cos(20 x), 0, 0)| <= 3,
// reached only on the x axis where cos(20 x) = sign(x): a thin ridge that
// few samples come near.
const std::string kRipples = "scene = sphere(1) + 0.1 * sin(20 * p.x)\n";

render::Audit audit_of(const std::string& text, size_t samples) {
  Compilation c = compile_ok(text);
  FrameInputs in{.params = c.scene->param_defaults()};
  return render::audit_scene(*c.scene, in, samples);
}

using render::Vec3;

double distance(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

TEST(AuditHunt, ClimbsAboveItsSamplesToTheFieldsConstant) {
  render::Audit a = audit_of(kRipples, 300);
  EXPECT_GT(a.hunted.value, a.largest + 0.01) << "the climb adds nothing to the samples";
  EXPECT_GT(a.hunted.value, 2.99);
  EXPECT_LE(a.hunted.value, 3 * (1 + 1e-9)) << "no difference quotient exceeds the field's constant";
  EXPECT_LE(a.hunt_evaluations, render::kAuditStarts * (render::kAuditRounds * render::kAuditTries + 1) * 10);
  // the pair reported is one: recompute its quotient apart from the audit
  Compilation c = compile_ok(kRipples);
  Tape tape = make_tape(c.scene->ir, c.scene->distance());
  Evaluator<double> ev(tape);
  const Vec3 &pa = a.hunted.a, &pb = a.hunted.b;
  Vec3 ab = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
  double q = std::fabs(ev.eval_one(pb[0], pb[1], pb[2]) - ev.eval_one(pa[0], pa[1], pa[2])) / distance(ab);
  EXPECT_NEAR(q, a.hunted.value, 1e-6 * q);
  EXPECT_GT(distance(ab), 0);
  EXPECT_LT(distance(ab), 1e-3);
  EXPECT_FALSE(a.exceeded()) << render::audit_text(a);
}

TEST(AuditHunt, IsDeterministic) {
  render::Audit a = audit_of(kRipples, 200), b = audit_of(kRipples, 200);
  EXPECT_EQ(a.hunted.value, b.hunted.value);
  EXPECT_EQ(a.hunted.a, b.hunted.a);
}

TEST(AuditHunt, ASettingBelowTheQuotientIsAnErrorAtTheSetting) {
  TempDir dir("audit");
  std::string low = dir / "low.sdf", sound = dir / "sound.sdf", scaled = dir / "scaled.sdf";
  write_file(low, kRipples + "render {\n  lipschitz = 2.9\n}\n");
  write_file(sound, kRipples + "render { lipschitz = 3 }\n");
  write_file(scaled, kRipples + "render { lipschitz = 2; step_scale = 0.5 }\n");  // every step d / 4
  std::string out, err;
  EXPECT_EQ(run_sdfc("audit --samples 300 " + low, &out, &err), 1) << out << err;
  EXPECT_NE(err.find("low.sdf:3:3: error[E0560]: render.lipschitz = 2.9 is below a difference quotient"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("help: set it to at least 3"), std::string::npos) << err;
  EXPECT_NE(out.find("render.lipschitz = 2.9: below the hunted quotient"), std::string::npos) << out;
  for (const std::string& ok : {sound, scaled}) {
    EXPECT_EQ(run_sdfc("audit --samples 300 " + ok, &out, &err), 0) << out << err;
    EXPECT_EQ(err.find("E0560"), std::string::npos) << err;
    EXPECT_NE(out.find(": at or above the hunted quotient"), std::string::npos) << out;
  }
}

// The finding: examples/monster.sdf stepped by d / 2.1 and
// examples/columns_detail.sdf by d / 1.8, below quotients of 2.136 and 2.174.
// The fields are the examples' own, with those settings put back in case
// the examples have dropped them.
TEST(AuditHunt, FindsTheExamplesSettingsTooLow) {
  for (auto [name, setting] : {std::pair{"monster", 2.1}, std::pair{"columns_detail", 1.8}}) {
    std::string text = read_file(source_dir() + "/examples/" + name + ".sdf");
    std::string kept;
    for (size_t at = 0; at < text.size();) {
      size_t end = std::min(text.find('\n', at), text.size());
      std::string line = text.substr(at, end - at);
      if (!line.starts_with("render {")) kept += line + "\n";  // the block is replaced below
      at = end + 1;
    }
    render::Audit a = audit_of(kept + "render { lipschitz = " + number_text(setting) + " }\n", 5000);
    EXPECT_TRUE(a.setting_too_low()) << name << ": " << render::audit_text(a);
    EXPECT_GT(a.hunted.value, setting) << name;
    std::printf("%-16s render.lipschitz %-4g hunted %.4f sampled %.4f\n", name, setting, a.hunted.value, a.largest);
  }
}

}  // namespace
}  // namespace sdf::test
