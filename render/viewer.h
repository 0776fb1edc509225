// The browser viewer: a scene -> one self-contained HTML page that renders
// it with WebGL2 (sdfc html).
//
// The page is viewer.html (embedded at configure time) with the scene's data
// as one JSON object: the fragment shader of each view the page offers
// (views.def's viewer column: shaded, steps, normals; a program each,
// compiled when first chosen), the
// fullscreen-triangle vertex shader, each view's uniforms with their sources
// and the values a host starts from (TargetShader::defaults), the params with
// their ranges, the camera `sdfc render` would use at its default size (the
// scene's, or the framed one: framing.h), whether the scene reads t, and the
// instanced groups' tables as base64 float32. Its JavaScript draws a
// fullscreen triangle into a canvas that fills the window, moves an orbit
// camera about the camera's target (drag rotates, the wheel zooms) and
// computes the camera basis as march_values() does (in double; GL rounds it
// to float), sets each param from a slider over its range, drives iTime from
// a play/pause button and a slider, and shows every shader, link or GL error
// on the page and through console.error.
//
// Test and timing hooks, read from the URL's fragment: `#test=WxH` renders
// one frame of each view named in `views=` (default `shaded`) at that size
// with the default camera, after `set=NAME:VALUE,...` and `t=T`, and writes
// each frame's rows top first as base64 RGBA into <pre id="result-VIEW">;
// `#bench=WxH&frames=N` draws N frames, each followed by a one-pixel
// readPixels, and writes the median frame time in ms into <pre id="bench">.
// Errors go into <pre id="errors">, so `chromium --headless --dump-dom`
// returns all of it. The page names no URL and loads nothing: one file.
// Deterministic: the same scene gives the same bytes.
#pragma once
#include <functional>
#include <string>

#include "glsl.h"
#include "targets.h"
#include "scene.h"

namespace sdf::render {

struct ViewerOptions {
  std::string scene_name = "scene";  // the page's title and the shaders' header comment
  // Called with the scene as drawn and each view's target shader before it
  // goes into the page (sdfc html checks the shader budget and glslang's
  // verdict here); once it returns false no further view is emitted and
  // viewer_page returns "".
  std::function<bool(const Scene& drawn, const TargetShader& shader)> accept_shader = {};
};

// The page, or "" when accept_shader refused a view's shader.
std::string viewer_page(const Scene& scene, const ViewerOptions& options = {});

}  // namespace sdf::render
