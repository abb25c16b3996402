#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_gltf_struct (tests/fuzz/gltf_struct/corpus/, committed; rerun
by hand): small real models from the Khronos sample assets (CC0-1.0; their LICENSE.md files are
copied to licences/) in the forms the mutator edits — .gltf with data-URI buffers, .glb with
images in buffer views, one image in the model's folder (texture.png, which the harness writes
there) — and the valid models of the byte-level target's corpus (tests/fuzz/gltf/corpus/).
The Khronos images are replaced by a 2x2 PNG (they are 20-150 KB each), except TextureTransformTest's
Arrow.png (867 bytes). Regression inputs (the findings) are added to corpus/ by hand, not here.

  tests/fuzz/gltf_struct/make_seeds.py [KHRONOS_MODELS_FOLDER]   (default /work/shared/assets/gltf)"""
import base64, json, os, shutil, struct, sys, zlib

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "corpus")
BYTE_CORPUS = os.path.join(HERE, "..", "gltf", "corpus")
KHRONOS = sys.argv[1] if len(sys.argv) > 1 else "/work/shared/assets/gltf"
DATA = "data:application/octet-stream;base64,"


def png2x2():
    raw = b"\0" + bytes([200, 120, 255, 255, 10, 20, 30, 255]) + b"\0" + bytes([90, 90, 255, 255, 128, 128, 255, 255])
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 2, 2, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def khronos(model):
    folder = os.path.join(KHRONOS, model, "glTF")
    with open(os.path.join(folder, model + ".gltf")) as f:
        doc = json.load(f)
    with open(os.path.join(folder, doc["buffers"][0]["uri"]), "rb") as f:
        return doc, bytearray(f.read()), folder


def data_uri(mime, data):
    return "data:" + mime + ";base64," + base64.b64encode(data).decode()


def as_gltf(doc, buf):
    doc["buffers"][0]["uri"] = DATA + base64.b64encode(bytes(buf)).decode()
    doc["buffers"][0]["byteLength"] = len(buf)
    return json.dumps(doc, separators=(",", ":")).encode()


def as_glb(doc, buf):
    doc["buffers"][0].pop("uri", None)
    doc["buffers"][0]["byteLength"] = len(buf)
    j = json.dumps(doc, separators=(",", ":")).encode()
    j += b" " * (-len(j) % 4)
    b = bytes(buf) + b"\0" * (-len(buf) % 4)
    body = struct.pack("<II", len(j), 0x4E4F534A) + j + struct.pack("<II", len(b), 0x004E4942) + b
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def append(doc, buf, data):
    """`data` at the end of buffer 0 (4-byte aligned) as a new buffer view; returns its index."""
    buf.extend(b"\0" * (-len(buf) % 4))
    doc["bufferViews"].append({"buffer": 0, "byteOffset": len(buf), "byteLength": len(data)})
    buf.extend(data)
    return len(doc["bufferViews"]) - 1


def two_sided_plane():
    seeds = {}
    doc, buf, _ = khronos("TwoSidedPlane")
    external = json.loads(json.dumps(doc))
    for image in external["images"]:
        image["uri"] = "texture.png"
    seeds["TwoSidedPlane-texture-file.gltf"] = as_gltf(external, buf)

    glb, glb_buf = json.loads(json.dumps(doc)), bytearray(buf)
    glb["images"] = [{"bufferView": append(glb, glb_buf, png2x2()), "mimeType": "image/png"} for _ in glb["images"]]
    seeds["TwoSidedPlane-images-in-views.glb"] = as_glb(glb, glb_buf)

    # The attributes and blocks the rewriters copy without reading them as numbers: a second uv
    # set, colours with a sparse block (unsigned indices, as glTF allows), a morph target.
    more = json.loads(json.dumps(doc))
    for image in more["images"]:
        image["uri"] = data_uri("image/png", png2x2())
    prim = more["meshes"][0]["primitives"][0]
    uv = dict(more["accessors"][prim["attributes"]["TEXCOORD_0"]])
    uv.pop("min", None), uv.pop("max", None)
    more["accessors"].append(uv)
    prim["attributes"]["TEXCOORD_1"] = len(more["accessors"]) - 1
    colours = append(more, buf, struct.pack("<24f", *([1.0, 0.5, 0.25, 1.0] * 6)))
    sparse_index = append(more, buf, bytes([2]))
    sparse_value = append(more, buf, struct.pack("<4f", 0.0, 1.0, 0.0, 1.0))
    more["accessors"].append({"bufferView": colours, "componentType": 5126, "count": 6, "type": "VEC4",
                              "sparse": {"count": 1, "indices": {"bufferView": sparse_index, "componentType": 5121},
                                         "values": {"bufferView": sparse_value}}})
    prim["attributes"]["COLOR_0"] = len(more["accessors"]) - 1
    offsets = append(more, buf, struct.pack("<18f", *([0.0, 0.1, 0.0] * 6)))
    more["accessors"].append({"bufferView": offsets, "componentType": 5126, "count": 6, "type": "VEC3",
                              "min": [0, 0.1, 0], "max": [0, 0.1, 0]})
    prim["targets"] = [{"POSITION": len(more["accessors"]) - 1}]
    seeds["TwoSidedPlane-more-attributes.gltf"] = as_gltf(more, buf)
    return seeds


def texture_transform_test():
    doc, buf, folder = khronos("TextureTransformTest")
    for image in doc["images"]:
        if image["uri"] == "Arrow.png":
            with open(os.path.join(folder, "Arrow.png"), "rb") as f:
                image["uri"] = data_uri("image/png", f.read())
        else:
            image["uri"] = data_uri("image/png", png2x2())
    return {"TextureTransformTest.gltf": as_gltf(doc, buf)}


def main():
    os.makedirs(OUT, exist_ok=True)
    seeds = {}
    with open(os.path.join(KHRONOS, "Cameras", "glTF-Embedded", "Cameras.gltf"), "rb") as f:
        seeds["Cameras.gltf"] = f.read()
    seeds.update(two_sided_plane())
    seeds.update(texture_transform_test())
    for name in ["quad.gltf", "quad.glb", "sparse.gltf", "hierarchy.gltf", "quantized.gltf", "strip.gltf", "fan.gltf",
                 "unindexed.gltf"]:
        with open(os.path.join(BYTE_CORPUS, name), "rb") as f:
            seeds["vkdemo-" + name] = f.read()
    for name, data in seeds.items():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)
    os.makedirs(os.path.join(HERE, "licences"), exist_ok=True)
    for model in ["Cameras", "TwoSidedPlane", "TextureTransformTest"]:
        shutil.copyfile(os.path.join(KHRONOS, model, "LICENSE.md"), os.path.join(HERE, "licences", model + ".LICENSE.md"))
    print(f"wrote {len(seeds)} seeds to {OUT}")


if __name__ == "__main__":
    main()
