#!/usr/bin/env bash
# Remakes every figure in docs/ that vkdemo can make, at today's defaults, and prints the numbers
# the captions quote. Usage, from anywhere: scripts/make-figures.sh [VKDEMO] (default build/vkdemo).
#
# Needs vkdemo, python3 (standard library only: the montages, crops and labels below),
# libfreetype6 and fonts-dejavu-core (the labels), xvfb (docs/window.png, the window under a
# virtual display). A documentation tool: the build and the tests do not use it. Every figure is
# made in a temporary folder and docs/ is written only when all of them are made. Takes about two
# minutes on lavapipe with 2 cores.
#
# Options are given only where a figure deliberately departs from the defaults, each with its
# reason. Not made here: docs/khronos-*.png, the reference screenshots that ship with Khronos'
# models (assets/gltf/SOURCES.md), copied unchanged.
# shellcheck disable=SC2054  # the commas are inside option values (--crop X,Y,W,H, --camera AZ,EL,D)
set -euo pipefail

vkdemo=${1:-build/vkdemo}
[[ $vkdemo == */* ]] && vkdemo=$(realpath "$vkdemo")
command -v "$vkdemo" >/dev/null || { echo "make-figures: no vkdemo at $vkdemo (usage: $0 [VKDEMO])" >&2; exit 2; }
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
out=$tmp/docs
mkdir "$out"
start=$SECONDS

# The image work: PPM/PGM and PNG in, 8-bit RGB PNG out, labels drawn by FreeType.
#   montage OUT --cols N [--gap PX] [--scale K] [--font PX] TILE...
#     TILE: [--box N] [--normalize] [--crop X,Y,W,H] [--label TEXT] FILE
#     --box N: N x N box filter in linear light; --normalize: a grey image over its own range;
#     --scale K: magnified K times without filtering; tiles row by row, --gap black pixels apart.
#   meandiff A B MASK: mean absolute difference /255 of A and B over the pixels MASK covers.
#   maxdiff A B: the largest difference of one channel, /255, at the files' own precision.
#   same A B: exit status 0 where A and B differ nowhere by more than 1/255.
cat >"$tmp/figtool.py" <<'PY'
import ctypes
import ctypes.util
import struct
import sys
import zlib


def read(path):
    """(width, height, channels, maxval, values) of a binary PPM/PGM or a non-interlaced PNG."""
    data = open(path, "rb").read()
    if data[:2] in (b"P5", b"P6"):
        fields, i = [], 2
        while len(fields) < 3:
            while data[i] in b" \t\r\n":
                i += 1
            if data[i:i + 1] == b"#":
                i = data.index(b"\n", i)
                continue
            j = i
            while data[j] not in b" \t\r\n":
                j += 1
            fields.append(int(data[i:j]))
            i = j
        w, h, maxval = fields
        c = 3 if data[:2] == b"P6" else 1
        body = data[i + 1:]
        if maxval < 256:
            return w, h, c, maxval, body[:w * h * c]
        return w, h, c, maxval, struct.unpack(">%dH" % (w * h * c), body[:2 * w * h * c])
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit("figtool: %s: neither PNM nor PNG" % path)
    pos, idat = 8, []
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    if ctype not in (0, 2, 4, 6) or depth not in (8, 16) or interlace:
        sys.exit("figtool: %s: only 8/16-bit grey or RGB(A), non-interlaced PNG" % path)
    c = {0: 1, 2: 3, 4: 2, 6: 4}[ctype]
    bpp = c * depth // 8
    stride = w * bpp
    raw = zlib.decompress(b"".join(idat))
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if f == 1:
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 255
        elif f == 2:
            line = bytearray((a + b) & 255 for a, b in zip(line, prev))
        elif f == 3:
            for i in range(stride):
                line[i] = (line[i] + (((line[i - bpp] if i >= bpp else 0) + prev[i]) >> 1)) & 255
        elif f == 4:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = prev[i]
                cc = prev[i - bpp] if i >= bpp else 0
                p = a + b - cc
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - cc)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else cc)) & 255
        rows.append(line)
        prev = line
    values = b"".join(rows)
    if depth == 16:
        return w, h, c, 65535, struct.unpack(">%dH" % (w * h * c), values)
    return w, h, c, 255, values


def rgb8(path, normalize=False):
    """An image as (width, height, bytearray of 8-bit RGB); alpha dropped, grey repeated."""
    w, h, c, maxval, v = read(path)
    if c in (2, 4):
        v = [x for i, x in enumerate(v) if i % c != c - 1]
        c -= 1
    lo, hi = (min(v), max(v)) if normalize else (0, maxval)
    scale = 255 / max(hi - lo, 1)
    if (lo, hi) == (0, 255):
        v8 = bytearray(v)
    else:
        v8 = bytearray(min(255, max(0, round((x - lo) * scale))) for x in v)
    if c == 1:
        v8 = bytearray(x for x in v8 for _ in range(3))
    return w, h, v8


def box(img, n):
    """Each n x n block's mean in linear light (sRGB decoded and encoded again)."""
    w, h, px = img
    lin = [((x / 255 + 0.055) / 1.055) ** 2.4 if x > 10 else x / 255 / 12.92 for x in range(256)]
    out = bytearray()
    for by in range(h // n):
        sums = [0.0] * (3 * (w // n))
        for y in range(by * n, by * n + n):
            row = px[3 * w * y:3 * w * (y + 1)]
            for x in range(w // n * n):
                o = 3 * (x // n)
                sums[o] += lin[row[3 * x]]
                sums[o + 1] += lin[row[3 * x + 1]]
                sums[o + 2] += lin[row[3 * x + 2]]
        for s in sums:
            m = s / (n * n)
            e = 12.92 * m if m <= 0.0031308 else 1.055 * m ** (1 / 2.4) - 0.055
            out.append(min(255, max(0, round(255 * e))))
    return w // n, h // n, out


def crop(img, x0, y0, cw, ch):
    w, h, px = img
    if x0 + cw > w or y0 + ch > h:
        sys.exit("figtool: crop %d,%d,%d,%d outside %dx%d" % (x0, y0, cw, ch, w, h))
    return cw, ch, bytearray().join(px[3 * (w * y + x0):3 * (w * y + x0 + cw)] for y in range(y0, y0 + ch))


def magnify(img, k):
    w, h, px = img
    out = bytearray()
    for y in range(h):
        row = px[3 * w * y:3 * w * (y + 1)]
        wide = bytearray().join(row[3 * x:3 * x + 3] * k for x in range(w))
        out += wide * k
    return w * k, h * k, out


class Face:
    """DejaVu Sans through FreeType (ctypes: libfreetype6 has no Python binding in Debian 12)."""

    def __init__(self, px):
        from ctypes import POINTER, Structure, byref, c_char_p, c_int, c_long, c_short, c_ubyte, c_uint, c_ulong, c_ushort, c_void_p

        class Generic(Structure):
            _fields_ = [("data", c_void_p), ("finalizer", c_void_p)]

        class Bitmap(Structure):
            _fields_ = [("rows", c_uint), ("width", c_uint), ("pitch", c_int), ("buffer", POINTER(c_ubyte)),
                        ("num_grays", c_ushort), ("pixel_mode", c_ubyte), ("palette_mode", c_ubyte), ("palette", c_void_p)]

        class GlyphSlot(Structure):
            _fields_ = [("library", c_void_p), ("face", c_void_p), ("next", c_void_p), ("glyph_index", c_uint),
                        ("generic", Generic), ("metrics", c_long * 8), ("linearHoriAdvance", c_long),
                        ("linearVertAdvance", c_long), ("advance", c_long * 2), ("format", c_uint),
                        ("bitmap", Bitmap), ("bitmap_left", c_int), ("bitmap_top", c_int)]

        class FaceRec(Structure):
            _fields_ = [("num_faces", c_long), ("face_index", c_long), ("face_flags", c_long), ("style_flags", c_long),
                        ("num_glyphs", c_long), ("family_name", c_char_p), ("style_name", c_char_p),
                        ("num_fixed_sizes", c_int), ("available_sizes", c_void_p), ("num_charmaps", c_int),
                        ("charmaps", c_void_p), ("generic", Generic), ("bbox", c_long * 4), ("units_per_EM", c_ushort),
                        ("ascender", c_short), ("descender", c_short), ("height", c_short),
                        ("max_advance_width", c_short), ("max_advance_height", c_short),
                        ("underline_position", c_short), ("underline_thickness", c_short),
                        ("glyph", POINTER(GlyphSlot)), ("size", c_void_p), ("charmap", c_void_p)]

        name = ctypes.util.find_library("freetype")
        if not name:
            sys.exit("figtool: no libfreetype (apt-get install libfreetype6)")
        ft = ctypes.CDLL(name)
        ft.FT_New_Face.argtypes = [c_void_p, c_char_p, c_long, POINTER(POINTER(FaceRec))]
        ft.FT_Set_Pixel_Sizes.argtypes = [POINTER(FaceRec), c_uint, c_uint]
        ft.FT_Load_Char.argtypes = [POINTER(FaceRec), c_ulong, c_int]
        lib, self.face = c_void_p(), POINTER(FaceRec)()
        font = b"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
        if ft.FT_Init_FreeType(byref(lib)) or ft.FT_New_Face(lib, font, 0, byref(self.face)):
            sys.exit("figtool: cannot open %s (apt-get install fonts-dejavu-core)" % font.decode())
        ft.FT_Set_Pixel_Sizes(self.face, 0, px)
        self.ft, self.px = ft, px

    def draw(self, img, x, baseline, text):
        """White text on img from x along the baseline, blended by FreeType's coverage."""
        w, h, px = img
        for ch in text:
            if self.ft.FT_Load_Char(self.face, ord(ch), 4):  # FT_LOAD_RENDER
                continue
            g = self.face.contents.glyph.contents
            bm = g.bitmap
            for r in range(bm.rows):
                for col in range(bm.width):
                    a = bm.buffer[r * bm.pitch + col]
                    X, Y = x + g.bitmap_left + col, baseline - g.bitmap_top + r
                    if a and 0 <= X < w and 0 <= Y < h:
                        o = 3 * (w * Y + X)
                        for k in range(3):
                            px[o + k] = (px[o + k] * (255 - a) + 255 * a) // 255
            x += g.advance[0] >> 6


def label(img, face, text):
    """A dark bar across the top of the tile with the text on it."""
    w, h, px = img
    bar = round(face.px * 1.5)
    px[:3 * w * bar] = bytes((17, 19, 21)) * (w * bar)
    face.draw(img, face.px // 2, round(face.px * 1.1), text)


def write_png(path, img):
    """8-bit RGB PNG, each row filtered by the usual heuristic (least sum of |signed bytes|)."""
    w, h, px = img
    stride = 3 * w
    prev = bytes(stride)
    chunks = []
    cost = lambda f: sum(b if b < 128 else 256 - b for b in f)
    for y in range(h):
        line = px[stride * y:stride * (y + 1)]
        left = bytes(3) + line[:-3]
        upleft = bytes(3) + prev[:-3]
        cands = [
            bytes(line),
            bytes((a - l) & 255 for a, l in zip(line, left)),
            bytes((a - p) & 255 for a, p in zip(line, prev)),
            bytes((a - ((l + p) >> 1)) & 255 for a, l, p in zip(line, left, prev)),
        ]
        paeth = bytearray(stride)
        for i, (a, l, p, c) in enumerate(zip(line, left, prev, upleft)):
            q = l + p - c
            pa, pb, pc = abs(q - l), abs(q - p), abs(q - c)
            paeth[i] = (a - (l if pa <= pb and pa <= pc else p if pb <= pc else c)) & 255
        cands.append(bytes(paeth))
        best = min(range(5), key=lambda k: cost(cands[k]))
        chunks.append(bytes((best,)) + cands[best])
        prev = line
    chunk = lambda kind, body: struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(b"".join(chunks), 9)) + chunk(b"IEND", b""))


def montage(args):
    outpath, cols, gap, scale, font = args[0], 1, 0, 1, 16
    tiles, opts, i = [], {}, 1
    while i < len(args):
        a = args[i]
        if a in ("--cols", "--gap", "--scale", "--font", "--box", "--crop", "--label"):
            opts[a], i = args[i + 1], i + 2
        elif a == "--normalize":
            opts[a], i = True, i + 1
        else:
            cols = int(opts.pop("--cols", cols))
            gap = int(opts.pop("--gap", gap))
            scale = int(opts.pop("--scale", scale))
            font = int(opts.pop("--font", font))
            img = rgb8(a, opts.pop("--normalize", False))
            if "--box" in opts:
                img = box(img, int(opts.pop("--box")))
            if "--crop" in opts:
                img = crop(img, *map(int, opts.pop("--crop").split(",")))
            if scale > 1:
                img = magnify(img, scale)
            if "--label" in opts:
                label(img, Face(font), opts.pop("--label"))
            tiles.append(img)
            i += 1
    tw, th = tiles[0][:2]
    if any(t[:2] != (tw, th) for t in tiles):
        sys.exit("figtool: %s: tiles of different sizes %s" % (outpath, [t[:2] for t in tiles]))
    rows = (len(tiles) + cols - 1) // cols
    W, H = cols * tw + (cols - 1) * gap, rows * th + (rows - 1) * gap
    px = bytearray(3 * W * H)
    for k, (_, _, t) in enumerate(tiles):
        x0, y0 = (k % cols) * (tw + gap), (k // cols) * (th + gap)
        for y in range(th):
            o = 3 * (W * (y0 + y) + x0)
            px[o:o + 3 * tw] = t[3 * tw * y:3 * tw * (y + 1)]
    write_png(outpath, (W, H, px))


def meandiff(a, b, mask):
    (_, _, pa), (_, _, pb), (_, _, pm) = rgb8(a), rgb8(b), rgb8(mask)
    covered = [i for i in range(0, len(pm), 3) if pm[i] or pm[i + 1] or pm[i + 2]]
    total = sum(abs(pa[i + k] - pb[i + k]) for i in covered for k in range(3))
    print("%.1f" % (total / (3 * len(covered))))


def same(a, b):
    """Exit 0 where a and b are the same size and no channel differs by more than 1/255."""
    (wa, ha, pa), (wb, hb, pb) = rgb8(a), rgb8(b)
    sys.exit(0 if (wa, ha) == (wb, hb) and all(abs(x - y) <= 1 for x, y in zip(pa, pb)) else 1)


def maxdiff(a, b):
    (*_, ma, va), (*_, mb, vb) = read(a), read(b)
    print("%.2f" % max(abs(x / ma - y / mb) * 255 for x, y in zip(va, vb)))


{"montage": montage, "meandiff": lambda a: meandiff(*a), "maxdiff": lambda a: maxdiff(*a), "same": lambda a: same(*a)}[sys.argv[1]](sys.argv[2:])
PY
fig() { python3 "$tmp/figtool.py" "$@"; }
# vkdemo's own lines (paths, timings) would drown what this prints; its errors still show.
render() { "$vkdemo" "$@" >/dev/null; }

# README's first figure: compare mode at the default view, as it comes.
render --mode compare -o "$out/compare.png"
echo "compare.png"

# Every mode at the default view (1280x720), each the 480x270 around the cylinder's foot at full
# resolution, so the relief is as close as the render has it. The last panel lowers the default
# light to 15 degrees (the azimuth kept), so that pom's self-shadows are long enough to see.
tiles=()
for mode in diffuse normal bump parallax steep pom displacement; do
  render --mode "$mode" -o "$tmp/mode-$mode.ppm"
  tiles+=(--crop 560,260,480,270 --label "$mode" "$tmp/mode-$mode.ppm")
done
render --mode pom --shadows --light -60,15 -o "$tmp/mode-shadows.ppm"
tiles+=(--crop 560,260,480,270 --label "pom --shadows, light -60,15" "$tmp/mode-shadows.ppm")
fig montage "$out/modes.png" --cols 4 --gap 4 --font 16 "${tiles[@]}"
echo "modes.png"

# --preset grazing, the view where each technique fails (its purpose), each mode at 1280x720,
# cropped where its failure shows and magnified 2x without filtering so pixels stay pixels.
tiles=()
for panel in "parallax|parallax: stones smear along the view|60,340,272,153" \
             "steep|steep: the layers show as steps|60,340,272,153" \
             "pom|POM: the outline stays the mesh's|690,40,272,153" \
             "displacement|displacement: the rim's seam parts|690,40,272,153"; do
  IFS='|' read -r mode text box <<<"$panel"
  render --preset grazing --mode "$mode" -o "$tmp/grazing-$mode.ppm"
  tiles+=(--crop "$box" --label "$text" "$tmp/grazing-$mode.ppm")
done
fig montage "$out/grazing.png" --cols 2 --scale 2 --font 20 "${tiles[@]}"
echo "grazing.png"

# Far away: a coarse material (64 texels a tile) seen from 6 units with the light behind the
# slab (azimuth 205), so the highlight covers the minified near half; 128x128 magnified 2x.
# The reference is the same view at 1024x1024 without the feature, box-filtered 8x8 in linear
# light (64 samples a pixel); the mask (--debug geometry-normal) is what the slab and cylinder cover.
far=(--mode normal --texture-size 64 --camera 25,20,6 --light 205,20)
render "${far[@]}" --size 128x128 --specular-aa off -o "$tmp/saa-off.ppm"
render "${far[@]}" --size 128x128 -o "$tmp/saa-on.ppm"
render "${far[@]}" --size 1024x1024 --specular-aa off -o "$tmp/saa-ref.ppm"
render "${far[@]}" --size 128x128 --debug geometry-normal -o "$tmp/saa-mask.ppm"
fig montage "$tmp/saa-ref128.png" --box 8 "$tmp/saa-ref.ppm"
fig montage "$out/specular-aa.png" --cols 3 --scale 2 "$tmp/saa-off.ppm" "$tmp/saa-on.ppm" "$tmp/saa-ref128.png"
echo "specular-aa.png: mean absolute difference from the reference over the covered pixels (/255):" \
  "off $(fig meandiff "$tmp/saa-off.ppm" "$tmp/saa-ref128.png" "$tmp/saa-mask.ppm")," \
  "on $(fig meandiff "$tmp/saa-on.ppm" "$tmp/saa-ref128.png" "$tmp/saa-mask.ppm")"

# vkdemo normals on the committed height image (512x512), and vkdemo heights on that map.
"$vkdemo" normals assets/cobbles-height.png -o "$tmp/cobbles-normal.png" >/dev/null
"$vkdemo" heights "$tmp/cobbles-normal.png" -o "$tmp/cobbles-recovered.png" >/dev/null
fig montage "$out/height-to-normal.png" --cols 2 --gap 8 assets/cobbles-height.png "$tmp/cobbles-normal.png"
echo "height-to-normal.png"
fig montage "$out/normal-to-height.png" --cols 3 --gap 8 "$tmp/cobbles-normal.png" "$tmp/cobbles-recovered.png" \
  --normalize assets/cobbles-height.png
echo "normal-to-height.png"

# glTF models, at the size of the Khronos screenshot each stands beside (docs/gltf.md), and from
# closer than the default framing (the bounding sphere with a 10% margin, which leaves the test
# models' cells a quarter of the picture), so the model fills the picture as in that screenshot.
render --model assets/gltf/NormalTangentTest/NormalTangentTest.glb --camera 0,0,3.1 --size 460x434 \
  -o "$out/vkdemo-normal-tangent-test.png"
render --model assets/gltf/NormalTangentMirrorTest/NormalTangentMirrorTest.glb --camera 0,0,3.6 --size 765x577 \
  -o "$out/vkdemo-normal-tangent-mirror-test.png"
# The avocado turned 30 degrees and seen from 15 above: its relief shows along the rim (README's command).
render --model assets/gltf/Avocado/Avocado.gltf --camera 30,15 --size 400x400 -o "$out/vkdemo-avocado.png"
render --model assets/gltf/NormalTangentMirrorTest/NormalTangentMirrorTest.glb --camera 0,0,3.6 --debug normal \
  --size 400x300 -o "$tmp/debug-normal.ppm"
fig montage "$out/vkdemo-debug-normal.png" "$tmp/debug-normal.ppm"
echo "vkdemo-normal-tangent-test.png vkdemo-normal-tangent-mirror-test.png vkdemo-avocado.png vkdemo-debug-normal.png"

# vkdemo tangents --force, each method, on the mirror test, then --debug tangent (docs/tangents.md).
for method in mikktspace average; do
  choice=()
  [[ $method == average ]] && choice=(--tangents average)
  "$vkdemo" tangents assets/gltf/NormalTangentMirrorTest/NormalTangentMirrorTest.glb --force "${choice[@]}" \
    -o "$tmp/mirror-$method.glb" >/dev/null
  render --model "$tmp/mirror-$method.glb" --debug tangent --size 512x512 -o "$tmp/tangent-$method.png"
  fig montage "$out/tangent-mirror-$method.png" "$tmp/tangent-$method.png"
done
echo "tangent-mirror-mikktspace.png tangent-mirror-average.png: largest channel difference" \
  "$(fig maxdiff "$tmp/tangent-mikktspace.png" "$tmp/tangent-average.png")/255 (16-bit renders)"

# The case vkdemo bench bake measures: its meshes (--keep, in $tmp), baked at the bench's 2048²
# (the caption's case; the command's default is 1024), then rendered from the --gltf output. The
# view looks along the plane from 1.3 units with the light 20 degrees up, where the bumps show.
bench=$(TMPDIR=$tmp "$vkdemo" bench bake --keep --no-blender --reps 1 | sed -n 's/^ *files kept in //p')
"$vkdemo" bake --high "$bench/high.glb" --low "$bench/low.glb" --size 2048 -o "$tmp/baked-normal.png" \
  --height "$tmp/baked-height.png" --gltf "$tmp/baked.glb" >/dev/null
view=(--camera 30,14,1.3 --light -60,20 --size 480x270)
render --model "$bench/high.glb" "${view[@]}" -o "$out/bake-high.png"
render --model "$bench/low.glb" "${view[@]}" -o "$out/bake-low.png"
render --model "$tmp/baked.glb" --mode normal "${view[@]}" -o "$out/bake-normal.png"
render --model "$tmp/baked.glb" --mode pom "${view[@]}" -o "$out/bake-pom.png"
echo "bake-high.png bake-low.png bake-normal.png bake-pom.png"

# The window in compare mode under a virtual display; 12 frames, so the times it shows are of a
# frame after the first (whose pipelines lavapipe compiles). Its closing lines give the frame rate.
echo "window.png (load average $(cut -d' ' -f1 /proc/loadavg)):"
xvfb-run -a -s "-screen 0 1920x1080x24" "$vkdemo" --window --mode compare --frames 12 --screenshot "$out/window.png"

# A figure whose pixels are those of the committed one within 1/255 (lavapipe's rounding, the PNG
# encoder's choices) keeps the committed file, so a rerun adds no blob to the repository.
kept=()
for new in "$out"/*.png; do
  old=docs/${new##*/}
  if [[ -f $old ]] && fig same "$old" "$new"; then kept+=("${new##*/}"); rm "$new"; fi
done
shopt -s nullglob
written=("$out"/*.png)
if ((${#written[@]})); then mv "${written[@]}" docs/; fi
echo "make-figures: ${#written[@]} figures written to docs/, ${#kept[@]} as committed (${kept[*]:-none}), in $((SECONDS - start)) s"
