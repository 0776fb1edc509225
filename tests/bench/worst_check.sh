#!/bin/sh
# Adversarial inputs for `sdfc check`, each under every limit or stopped by
# one: prints the time, the peak memory and the first diagnostic of each.
# Usage: tests/bench/worst_check.sh [path/to/sdfc]   (BENCHMARKS.md quotes it)
sdfc=${1:-build/sdfc}
dir=$(mktemp -d)
python3 - "$dir" <<'PY'
import sys
d = sys.argv[1]
def put(name, lines): open(f"{d}/{name}.sdf", "w").write("\n".join(lines) + "\n")
chain = lambda arg, scene: ["fn f0(x) = x"] + [f"fn f{k}(x) = f{k-1}({arg[0]}) + f{k-1}({arg[1]})" for k in range(1, 41)] + [scene]
put("fn_chain_same_arg", chain(("x", "x"), "scene = sphere(1) + 0 * f40(p.x)"))
put("fn_chain_unused", chain(("x", "x"), "scene = sphere(1)"))
put("fn_chain_different_args", chain(("x * 2", "2 * x"), "scene = sphere(1) + 0 * f40(p.x)"))
put("nested_loops_3x1024", ["scene = union(for i in 0..1024 { union(for j in 0..1024 { union(for k in 0..1024 { sphere(1) }) }) })"])
put("loops_at_trip_limit", ["scene = union(for i in 0..64 { union(for j in 0..1023 { sphere(1) }) })"])
put("grid_at_node_limit", ["fn row(y) = union(for i in 0..1024 { translate(sphere(0.4), vec3(i, y, 0)) })",
                           "scene = union(for j in 0..48 { row(j) })"])
put("warps_of_warps", ["fn g0(s) = s"] + [f"fn g{k}(s) = union(g{k-1}(s), translate(g{k-1}(s), vec3(0.001 * {k}, 0, 0)))" for k in range(1, 41)]
    + ["scene = g40(sphere(1))"])
put("let_chain_255", ["let a0 = p.x"] + [f"let a{i} = a{i-1} + 1" for i in range(1, 255)] + ["scene = a254"])
PY
for f in "$dir"/*.sdf; do
  /usr/bin/time -f "%e s %M KiB" "$sdfc" check "$f" >/dev/null 2>"$dir/err" </dev/null
  printf '%-26s %s  %s\n' "$(basename "$f" .sdf)" "$(tail -1 "$dir/err")" "$(grep -o 'error\[E[0-9]*\]' "$dir/err" | head -1)"
done
(ulimit -v 1048576; /usr/bin/time -f "%e s %M KiB" "$sdfc" check /dev/zero 2>&1 >/dev/null | tail -1 | sed 's/^/dev_zero                   /')
(yes | (ulimit -v 1048576; /usr/bin/time -f "%e s %M KiB" "$sdfc" check - 2>&1 >/dev/null) | tail -1 | sed 's/^/endless_pipe               /')
rm -rf "$dir"
