#!/usr/bin/env python3
"""Writes the glTF fuzz target's seed corpus (tests/fuzz/gltf/corpus/, committed; rerun by hand):
valid .gltf and .glb files that reach every part of the loader (indexed and not, strips and
fans, a node hierarchy, sparse accessors, quantized attributes, materials with embedded PNG
textures, samplers), and the broken cases of the loader's tests (cut, byte-flipped, out of range)."""
import base64, json, os, struct, zlib

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def png(w, h, rgba):
    raw = b"".join(b"\0" + bytes(rgba[y * w * 4:(y + 1) * w * 4]) for y in range(h))
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def quad(mode=4, indexed=True, sparse=False, quantized=False, hierarchy=False, image_in_buffer=False):
    pos = [-1, 1, 0, -1, -1, 0, 1, -1, 0, 1, 1, 0]
    nrm = [0, 0, 1] * 4
    tan = [1, 0, 0, 1] * 4
    buf = bytearray()
    views, accs = [], []
    def add(data, fmt, comp, count, typ, normalized=False, extra=None):
        while len(buf) % 4:
            buf.append(0)
        off = len(buf)
        buf.extend(struct.pack("<" + fmt * len(data), *data))
        views.append({"buffer": 0, "byteOffset": off, "byteLength": len(buf) - off})
        a = {"bufferView": len(views) - 1, "componentType": comp, "count": count, "type": typ}
        if normalized:
            a["normalized"] = True
        if extra:
            a.update(extra)
        accs.append(a)
        return len(accs) - 1
    p = add(pos, "f", 5126, 4, "VEC3", extra={"min": [-1, -1, 0], "max": [1, 1, 0]})
    n = add(nrm, "f", 5126, 4, "VEC3")
    if quantized:
        t = add([0, 0, 0, 65535, 65535, 65535, 65535, 0], "H", 5123, 4, "VEC2", normalized=True)
    else:
        t = add([0, 0, 0, 1, 1, 1, 1, 0], "f", 5126, 4, "VEC2")
    g = add(tan, "f", 5126, 4, "VEC4")
    attrs = {"POSITION": p, "NORMAL": n, "TEXCOORD_0": t, "TANGENT": g}
    prim = {"attributes": attrs, "material": 0, "mode": mode}
    if indexed:
        prim["indices"] = add([0, 1, 2, 0, 2, 3] if mode == 4 else [0, 1, 3, 2], "H", 5123, 6 if mode == 4 else 4, "SCALAR")
    if sparse:
        idx = add([1], "H", 5123, 1, "SCALAR")
        val = add([-1.5, -1.5, 0.25], "f", 5126, 1, "VEC3")
        accs[p]["sparse"] = {"count": 1, "indices": {"bufferView": accs[idx]["bufferView"], "componentType": 5123},
                             "values": {"bufferView": accs[val]["bufferView"]}}
    texels = []
    for j in range(4):
        for i in range(4):
            texels += [128 + 20 * (i - 2), 128 + 20 * (j - 2), 240, 255]
    image_bytes = png(4, 4, texels)
    if image_in_buffer:
        while len(buf) % 4:
            buf.append(0)
        off = len(buf)
        buf.extend(image_bytes)
        views.append({"buffer": 0, "byteOffset": off, "byteLength": len(image_bytes)})
        images = [{"bufferView": len(views) - 1, "mimeType": "image/png"}]
    else:
        images = [{"uri": "data:image/png;base64," + base64.b64encode(image_bytes).decode()}]
    doc = {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": len(buf)}],
        "bufferViews": views, "accessors": accs,
        "images": images,
        "samplers": [{"magFilter": 9728, "minFilter": 9987, "wrapS": 33071, "wrapT": 33648}],
        "textures": [{"source": 0, "sampler": 0}],
        "materials": [{"normalTexture": {"index": 0, "scale": 0.8}, "occlusionTexture": {"index": 0, "strength": 0.5},
                       "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicRoughnessTexture": {"index": 0}},
                       "emissiveTexture": {"index": 0, "texCoord": 1}, "emissiveFactor": [0.1, 0.1, 0.1],
                       "alphaMode": "MASK", "alphaCutoff": 0.3, "doubleSided": True}],
        "meshes": [{"primitives": [prim, {"attributes": {"POSITION": p}, "mode": 1}]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0,
    }
    if quantized:
        doc["extensionsUsed"] = doc["extensionsRequired"] = ["KHR_mesh_quantization"]
    if hierarchy:
        doc["nodes"] = [{"translation": [1, 2, 3], "rotation": [0, 0.7071, 0, 0.7071], "scale": [2, 2, 2], "children": [1]},
                        {"matrix": [1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], "mesh": 0}]
    return doc, bytes(buf)


def as_gltf(doc, buf):
    doc = json.loads(json.dumps(doc))
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(buf).decode()
    return json.dumps(doc).encode()


def as_glb(doc, buf):
    j = json.dumps(doc).encode()
    j += b" " * (-len(j) % 4)
    b = buf + b"\0" * (-len(buf) % 4)
    body = struct.pack("<II", len(j), 0x4E4F534A) + j + struct.pack("<II", len(b), 0x004E4942) + b
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def main():
    os.makedirs(OUT, exist_ok=True)
    seeds = {}
    for name, kw in {"quad": {}, "strip": {"mode": 5}, "fan": {"mode": 6}, "unindexed": {"indexed": False},
                     "sparse": {"sparse": True}, "quantized": {"quantized": True}, "hierarchy": {"hierarchy": True}}.items():
        doc, buf = quad(**kw)
        seeds[name + ".gltf"] = as_gltf(doc, buf)
    doc, buf = quad(image_in_buffer=True)
    glb = as_glb(doc, buf)
    seeds["quad.glb"] = glb
    seeds["cut.glb"] = glb[: len(glb) // 2]
    flipped = bytearray(glb)
    for k in range(40, len(flipped), 97):
        flipped[k] ^= 0x5A
    seeds["flipped.glb"] = bytes(flipped)
    bad = json.loads(seeds["quad.gltf"])
    bad["accessors"][0]["count"] = 4000
    seeds["range.gltf"] = json.dumps(bad).encode()
    bad = json.loads(seeds["quad.gltf"])
    bad["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    seeds["draco.gltf"] = json.dumps(bad).encode()
    bad = json.loads(seeds["quad.gltf"])
    bad["nodes"] = [{"mesh": 0, "children": [0]}]
    seeds["cycle.gltf"] = json.dumps(bad).encode()
    seeds["broken.gltf"] = seeds["quad.gltf"][:300]
    for name, data in seeds.items():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)
    print(f"wrote {len(seeds)} seeds to {OUT}")


if __name__ == "__main__":
    main()
