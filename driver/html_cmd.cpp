// sdfc html: the self-contained browser viewer (render/viewer.h), one
// HTML file that renders the scene with WebGL2.
#include <cstdio>
#include <string>

#include "commands.h"
#include "driver.h"
#include "shader_budget.h"
#include "viewer.h"

namespace sdf::driver {
namespace {

struct HtmlArgs {
  std::string scene, out;
  size_t budget = kHardInlinedLines;
};

int cmd_html(const HtmlArgs& a) {
  refuse_input_as_output(a.scene, a.out);
  auto c = load(a.scene);
  if (!c) return kInputError;
  // The views share map() and its call count (render/shader.h march_main),
  // so the first view's budget verdict is every view's: checked, and warned,
  // once. Every view's shader passes glslang (WebGL2's profile) first, as
  // every shader sdfc writes.
  bool checked = false;
  int rc = kInputError;
  auto accept = [&](const Scene& drawn, const render::TargetShader& t) {
    if (!checked && !within_budget(drawn, t.shader, a.budget, ShaderUse::Page)) return false;
    checked = true;
    GlslCheck check = render::validate_target(t);
    if (!check.ok) {
      std::fprintf(stderr, "sdfc: internal compiler error: glslang rejected the page's webgl2 shader:\n%s", check.log.c_str());
      rc = kInternal;
    }
    return check.ok;
  };
  std::string page = render::viewer_page(*c->scene, {.scene_name = base_name(a.scene), .accept_shader = accept});
  if (page.empty()) return rc;
  return write_output(a.out, page) ? kOk : kInputError;
}

}  // namespace

Command add_html_command(CLI::App& app) {
  auto a = std::make_shared<HtmlArgs>();
  auto* html = app.add_subcommand("html", "Write a self-contained HTML page that renders the scene with WebGL2");
  html->add_option("SCENE", a->scene, "the .sdf file ('-' for standard input)")->required();
  html->add_option("-o,--output", a->out, "the HTML file to write ('-' for standard output)")->required();
  html->add_option("--shader-budget", a->budget,
                   "refuse a scene whose map() has more lines than this, as render does (0 for no limit)")
      ->capture_default_str();
  add_import_flag(html);
  return {html, [a] { return cmd_html(*a); }};
}

}  // namespace sdf::driver
