// sdfc eval: the scene's distance at points on the CPU. The points (--at, or
// a file of text, raw f32/f64 or .npy) are streamed a chunk at a time, each
// chunk split among the threads, each with its own evaluator; the distances
// go out in the chunk's order, so the output is the same on any number of
// threads.
#include <algorithm>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "driver.h"
#include "input.h"
#include "interp.h"
#include "parallel.h"
#include "points.h"
#include "tape.h"

namespace sdf::driver {
namespace {

// The eval command's own flags, beside the EvalArgs it shares with probe.
struct EvalIo {
  std::string format, input_format, output_format, output = "-";
  unsigned threads = 0;  // 0: every core
};

// The input bytes read at a time, shared by the threads: memory stays a few
// times this whatever the input's size.
constexpr size_t kEvalChunkBytes = size_t{4} << 20;

std::optional<PointFormat> format_flag(const std::string& value, const char* flag) {
  if (value.empty()) return std::nullopt;
  std::optional<PointFormat> f = point_format_named(value);
  if (!f) throw UsageError{std::string(flag) + " expects text, f32, f64 or npy, got '" + value + "'"};
  return f;
}

// The output format: --output-format, else --format, else npy for a name
// ending in .npy, else text.
PointFormat output_format(const EvalIo& io) {
  if (auto f = format_flag(io.output_format, "--output-format")) return *f;
  if (auto f = format_flag(io.format, "--format")) return *f;
  return io.output.size() > 4 && io.output.ends_with(".npy") ? PointFormat::Npy : PointFormat::Text;
}

// Each worker holds an evaluator and its share of a chunk (parallel.h
// worker_count's bound): a streamed chunk is split into a piece a worker,
// points from --at are one piece.
unsigned eval_threads(const EvalIo& io, bool streamed) {
  if (io.threads > kMaxWorkers)
    throw UsageError{"--threads " + std::to_string(io.threads) + " is over the limit of " + std::to_string(kMaxWorkers)};
  return static_cast<unsigned>(worker_count(streamed ? kMaxWorkers : 1, io.threads));
}

// One thread's share of a chunk: its bytes in, its encoded distances out.
template <class T>
struct EvalPiece {
  std::string_view in;
  size_t first_byte = 0, lines = 0;
  Points<T> pts;
  std::vector<T> d;
  std::string out;
  std::optional<PointsError> error;
};

template <class T>
void eval_piece(EvalPiece<T>& p, Evaluator<T>& ev, const PointReader& in, PointFormat out) {
  p.pts.clear();
  p.out.clear();
  p.error.reset();
  PointsError e;
  bool ok = in.format() == PointFormat::Text ? parse_points_into(p.in, p.pts, p.lines, e)
                                             : decode_points(p.in, point_stride(in.format(), in.npy_f64()) == 24, p.pts, e);
  if (!ok) {
    e.byte += p.first_byte;
    p.error = e;
    return;
  }
  p.d.resize(p.pts.size());
  ev.eval(p.pts.x.data(), p.pts.y.data(), p.pts.z.data(), p.pts.size(), p.d.data());
  encode_distances(p.d.data(), p.d.size(), out, p.out);
}

// Splits a chunk into pieces of about equal size at line ends (text) or
// point boundaries (binary: stride bytes a point).
template <class T>
void split_chunk(std::string_view chunk, size_t first_byte, size_t stride, std::vector<EvalPiece<T>>& pieces) {
  size_t n = pieces.size(), at = 0;
  for (size_t i = 0; i < n; ++i) {
    size_t end = i + 1 == n ? chunk.size() : std::max(at, chunk.size() * (i + 1) / n);
    if (stride) {
      end -= (end - at) % stride;
    } else if (end < chunk.size()) {
      size_t nl = chunk.find('\n', end);
      end = nl == std::string_view::npos ? chunk.size() : nl + 1;
    }
    pieces[i].in = chunk.substr(at, end - at);
    pieces[i].first_byte = first_byte + at;
    pieces[i].lines = 0;
    at = end;
  }
}

template <class T>
struct EvalRun {
  std::vector<std::unique_ptr<Evaluator<T>>> evs;
  std::vector<EvalPiece<T>> pieces;

  EvalRun(const Tape& tape, unsigned threads, const EvalArgs& args, const std::vector<double>& params) : pieces(threads) {
    for (unsigned i = 0; i < threads; ++i) {
      evs.push_back(std::make_unique<Evaluator<T>>(tape));
      evs.back()->set_time(args.time);
      for (size_t k = 0; k < params.size(); ++k) evs.back()->set_param(k, params[k]);
    }
  }
};

// Streams the points file through the threads into out; kInputError after a
// message on a bad input.
template <class T>
int stream_points(EvalRun<T>& run, PointReader& in, const std::string& name, PointFormat format, Output& out) {
  std::string_view chunk;
  size_t first_byte = 0, line_base = 0;
  size_t stride = point_stride(in.format(), in.npy_f64());
  while (in.next(kEvalChunkBytes, chunk, first_byte)) {
    split_chunk(chunk, first_byte, stride, run.pieces);
    run_parallel(run.pieces.size(), [&](size_t i) { eval_piece(run.pieces[i], *run.evs[i], in, format); });
    for (EvalPiece<T>& p : run.pieces) {  // a chunk with an error writes nothing
      if (p.error) {
        if (p.error->line) p.error->line += line_base;
        std::fprintf(stderr, "%s\n", terminal_text(points_error_text(name, *p.error)).c_str());
        return kInputError;
      }
      line_base += p.lines;
    }
    for (EvalPiece<T>& p : run.pieces)
      if (!out.write(p.out)) return kInputError;
  }
  if (in.error()) {
    std::fprintf(stderr, "%s\n", terminal_text(points_error_text(name, *in.error())).c_str());
    return kInputError;
  }
  return kOk;
}

template <class T>
int eval_points(const Scene& scene, const EvalArgs& args, const EvalIo& io) {
  std::vector<double> params = param_values(scene, args.sets);
  PointFormat format = output_format(io);
  std::optional<PointFormat> in_format = format_flag(io.input_format, "--input-format");
  if (!in_format) in_format = format_flag(io.format, "--format");
  unsigned threads = eval_threads(io, !args.points.empty());
  refuse_input_as_output(args.scene, io.output);
  if (!args.points.empty()) refuse_input_as_output(args.points, io.output);
  std::unique_ptr<PointReader> in;
  std::string name = args.points == "-" ? "<stdin>" : args.points, why;
  if (!args.points.empty() && !(in = PointReader::open(args.points, in_format, why))) {
    std::fprintf(stderr, "sdfc: error: cannot read %s: %s\n", shown_input(args.points).c_str(), why.c_str());
    return kInputError;
  }
  std::optional<size_t> count = in ? in->count() : std::optional<size_t>(args.at.size());
  if (format == PointFormat::Npy && !count)
    throw UsageError{"npy output needs the number of points before they are read: give them as .npy, as raw f32/f64 "
                     "in a file, or with --at (or write f32/f64 and reshape)"};
  std::optional<Points<T>> at = in ? std::nullopt : gather_points<T>(args);
  Tape tape = make_tape(scene.ir, scene.distance());
  EvalRun<T> run(tape, threads, args, params);
  auto out = open_or_say(io.output);
  if (!out) return kInputError;
  if (format == PointFormat::Npy && !out->write(npy_header(sizeof(T) == 8, *count))) return kInputError;
  int rc = kOk;
  if (in) {
    rc = stream_points(run, *in, name, format, *out);
  } else {
    EvalPiece<T>& p = run.pieces[0];
    p.d.resize(at->size());
    run.evs[0]->eval(at->x.data(), at->y.data(), at->z.data(), at->size(), p.d.data());
    encode_distances(p.d.data(), p.d.size(), format, p.out);
    if (!out->write(p.out)) rc = kInputError;
  }
  if (rc == kOk && out->commit()) return kOk;
  if (!out->why().empty()) std::fprintf(stderr, "sdfc: error: cannot write %s: %s\n", shown(io.output).c_str(), out->why().c_str());
  return kInputError;
}

int cmd_eval(const EvalArgs& args, const EvalIo& io) {
  check_point_source(args);
  check_time(args.time);
  auto c = load(args.scene);
  if (!c) return kInputError;
  return args.use_double ? eval_points<double>(*c->scene, args, io) : eval_points<float>(*c->scene, args, io);
}

struct EvalCmd {
  EvalArgs args;
  EvalIo io;
};

}  // namespace

Command add_eval_command(CLI::App& app) {
  auto a = std::make_shared<EvalCmd>();
  EvalArgs& ea = a->args;
  EvalIo& eio = a->io;
  auto* eval = app.add_subcommand("eval", "Evaluate the scene's distance at points on the CPU");
  eval->add_option("SCENE", ea.scene, "the .sdf file ('-' for standard input)")->required();
  eval->add_option("--time", ea.time, "the time t")->transform(number_flag())->capture_default_str();
  eval->add_option("--set", ea.sets, "set a param: NAME=VALUE (repeatable)");
  eval->add_flag("--double", ea.use_double, "evaluate in double precision (the reference)");
  eval->add_option("--at", ea.at, "points X,Y,Z (one or more)")->expected(1, -1);
  eval->add_option("--points", ea.points, "a file of points ('-' for standard input): text (three numbers a line), raw f32/f64 x,y,z triples or .npy (N, 3)");
  eval->add_option("--format", eio.format, "text, f32, f64 or npy: the points' format and the output's (default text; npy found by its name or magic)");
  eval->add_option("--input-format", eio.input_format, "the points' format, over --format");
  eval->add_option("--output-format", eio.output_format, "the output's format, over --format (npy writes an (N,) array of the evaluation's type)");
  eval->add_option("-o,--output", eio.output, "the output file (default: standard output; a name ending .npy writes npy)");
  eval->add_option("--threads", eio.threads, "threads evaluating (default: every core)")
      ->transform(count_flag())
      ->check(CLI::PositiveNumber);
  add_import_flag(eval);
  return {eval, [a] { return cmd_eval(a->args, a->io); }};
}

}  // namespace sdf::driver
