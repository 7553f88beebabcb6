#!/usr/bin/env bash
# Makes docs/images/gallery.png: scenes/gallery.yaml rendered by diorama-play at 1280x720 with
# MSAA 4, and each sphere's shading model written next to it by ffmpeg's drawtext filter (ffmpeg
# is in scripts/setup.sh's list already; the font is Debian's fonts-dejavu-core). The label
# positions are the spheres' centres and radii projected with the scene's own camera (the
# player's perspective: vertical field of view, 16:9), so moving a sphere in the scene moves
# its label. Usage: scripts/gallery-picture.sh [BUILD_DIR [OUT.png]]
#   BUILD_DIR  a configured build folder with diorama-compile and diorama-play (build/release)
#   OUT.png    where the labelled picture goes (docs/images/gallery.png)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
out=${2:-docs/images/gallery.png}
font=/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf
for exe in "$build/compiler/diorama-compile" "$build/player/diorama-play"; do
  [ -x "$exe" ] || { echo "build $exe first (cmake --build $build)" >&2; exit 2; }
done
[ -f "$font" ] || { echo "$font is missing: install fonts-dejavu-core (scripts/setup.sh)" >&2; exit 2; }
command -v ffmpeg >/dev/null || { echo "ffmpeg is missing (scripts/setup.sh installs it)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$build/compiler/diorama-compile" scenes/gallery.yaml -o "$work/gallery.pack" -q
"$build/player/diorama-play" "$work/gallery.pack" --size 1280x720 --msaa 4 -o "$work/plain.png" 2>/dev/null

# The drawtext filters: each sphere's label centred above (back row) or below (front row) it. The scene is read with regular
# expressions, not a YAML parser, so the script needs nothing beyond Python's standard library;
# it fails when it does not find the camera or a sphere it has no label for.
filters=$(python3 - scenes/gallery.yaml "$font" <<'PY'
import math, re, sys
text = open(sys.argv[1]).read()
font = sys.argv[2]
W, H = 1280, 720
def vec(key):
    m = re.search(r"^\s+" + key + r":\s*\[([^\]]+)\]", text, re.M)
    if not m: sys.exit(f"gallery-picture: no camera {key} in {sys.argv[1]}")
    return [float(v) for v in m.group(1).split(",")]
eye, at = vec("position"), vec("look_at")
fov = float(re.search(r"^\s+fov:\s*([0-9.]+)", text, re.M).group(1))
radius = float(re.search(r"type: sphere, radius: ([0-9.]+)", text).group(1))
labels = {  # one or two lines each: the shading value first, then what sets it apart
    "lambert": ["lambert"], "phong": ["phong"], "phong_hemisphere_texture": ["phong_hemisphere_", "texture"],
    "phong_environment": ["phong_environment"], "unlit": ["unlit"], "blinn_phong": ["blinn_phong"],
    "toon": ["toon", "hull outline"], "cook_torrance_ggx": ["cook_torrance", "ggx"],
    "cook_torrance_beckmann": ["cook_torrance", "beckmann"], "ward": ["ward"],
    "ashikhmin_shirley": ["ashikhmin_shirley"], "pbr_metal": ["pbr", "metallic 1"],
    "pbr_dielectric": ["pbr", "metallic 0"], "custom_stripes": ["custom", "stripes.glsl"],
}
def sub(a, b): return [x - y for x, y in zip(a, b)]
def dot(a, b): return sum(x * y for x, y in zip(a, b))
def cross(a, b): return [a[1]*b[2] - a[2]*b[1], a[2]*b[0] - a[0]*b[2], a[0]*b[1] - a[1]*b[0]]
def unit(v): return [c / math.sqrt(dot(v, v)) for c in v]
f = unit(sub(at, eye)); r = unit(cross(f, [0, 1, 0])); u = cross(r, f)
t = math.tan(math.radians(fov) / 2)
line = 19  # pixels from one line of a label to the next
def project(p):
    d = sub(p, eye); z = dot(d, f)
    return W * (1 + dot(d, r) / z / (t * W / H)) / 2, H * (1 - dot(d, u) / z / t) / 2
out = []
for name, x, y, z in re.findall(r"^  (\w+): \{ model: sphere, .*translate: \[([-0-9.]+), ([-0-9.]+), ([-0-9.]+)\] \}", text, re.M):
    if name not in labels: sys.exit(f"gallery-picture: no label for the sphere '{name}'")
    cx, _ = project([float(x), float(y), float(z)])
    _, top = project([float(x), float(y) + radius, float(z)])
    _, bottom = project([float(x), float(y) - radius, float(z)])
    # The back row's names above it, the front row's below, so neither covers a sphere.
    lines = labels[name]
    y0 = top - 8 - line * len(lines) if float(z) < 0 else bottom + 8
    for k, words in enumerate(lines):
        out.append(f"drawtext=fontfile={font}:text='{words}':fontsize=15:fontcolor=white:box=1:"
                   f"boxcolor=black@0.6:boxborderw=3:x={cx:.0f}-text_w/2:y={y0 + k * line:.0f}")
if sum(len(labels[n]) for n in labels) != len(out): sys.exit(f"gallery-picture: {len(out)} label lines drawn of {sum(len(v) for v in labels.values())}: a sphere is missing")
print(",".join(out))
PY
)
ffmpeg -hide_banner -loglevel error -y -i "$work/plain.png" -vf "$filters" "$work/labelled.png"
mkdir -p "$(dirname "$out")"
mv "$work/labelled.png" "$out"
echo "wrote $out"
