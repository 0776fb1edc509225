// sdfc html: the self-contained browser viewer (runtime/render/viewer.h), one
// HTML file that renders the scene with WebGL2.
#include <string>

#include "commands.h"
#include "driver.h"
#include "viewer.h"

namespace sdf::driver {
namespace {

struct HtmlArgs {
  std::string scene, out;
};

int cmd_html(const HtmlArgs& a) {
  refuse_input_as_output(a.scene, a.out);
  auto c = load(a.scene);
  if (!c) return kInputError;
  std::string page = render::viewer_page(*c->scene, {.scene_name = base_name(a.scene)});
  return write_output(a.out, page) ? kOk : kInputError;
}

}  // namespace

Command add_html_command(CLI::App& app) {
  auto a = std::make_shared<HtmlArgs>();
  auto* html = app.add_subcommand("html", "Write a self-contained HTML page that renders the scene with WebGL2");
  html->add_option("SCENE", a->scene, "the .sdf file ('-' for standard input)")->required();
  html->add_option("-o,--output", a->out, "the HTML file to write ('-' for standard output)")->required();
  add_import_flag(html);
  return {html, [a] { return cmd_html(*a); }};
}

}  // namespace sdf::driver
