#include "gltf_mutator.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <functional>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

// libFuzzer's byte mutations, callable from a custom mutator.
extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t maxSize);

namespace vkdemo::fuzz {
namespace {

using json = nlohmann::json;
using Bytes = std::vector<uint8_t>;

struct Rng {
  std::mt19937_64 engine;
  size_t below(size_t n) { return n ? size_t(engine() % n) : 0; }
  bool oneIn(size_t n) { return below(n) == 0; }
  template <class T> const T& pick(const std::vector<T>& v) { return v[below(v.size())]; }
  template <class T> T pickOf(std::initializer_list<T> list) { return *(list.begin() + below(list.size())); }
};

// ---- the input: JSON and the bytes of its buffers ------------------------------------------

struct Doc {
  json gltf;
  bool glb = false;
  Bytes bin; // the .glb's BIN chunk
};

uint32_t word(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

void appendWord(std::string& s, uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); }

std::optional<Doc> decode(const uint8_t* data, size_t size) {
  Doc doc;
  const char* text = reinterpret_cast<const char*>(data);
  size_t textSize = size;
  if (size >= 20 && std::memcmp(data, "glTF", 4) == 0) {
    // Chunk lengths are taken as far as the bytes go: a damaged container still has JSON to mutate.
    doc.glb = true;
    textSize = std::min<size_t>(word(data + 12), size - 20);
    text += 20;
    const size_t bin = 20 + textSize;
    if (bin + 8 <= size) {
      const size_t binSize = std::min<size_t>(word(data + bin), size - bin - 8);
      doc.bin.assign(data + bin + 8, data + bin + 8 + binSize);
    }
  }
  // What nests deeper than any glTF is dropped: copying and dumping the JSON recurse.
  const json::parser_callback_t shallow = [](int depth, json::parse_event_t, json&) { return depth <= 64; };
  doc.gltf = json::parse(text, text + textSize, shallow, /*allow_exceptions=*/false);
  if (!doc.gltf.is_object()) return std::nullopt;
  return doc;
}

std::string encode(const Doc& doc) {
  std::string text = doc.gltf.dump(-1, ' ', false, json::error_handler_t::replace);
  if (!doc.glb) return text;
  text.resize((text.size() + 3) / 4 * 4, ' ');
  Bytes bin = doc.bin;
  bin.resize((bin.size() + 3) / 4 * 4, 0);
  std::string out = "glTF";
  appendWord(out, 2);
  appendWord(out, uint32_t(20 + text.size() + (bin.empty() ? 0 : 8 + bin.size())));
  appendWord(out, uint32_t(text.size()));
  out += "JSON" + text;
  if (!bin.empty()) {
    appendWord(out, uint32_t(bin.size()));
    out.append("BIN\0", 4);
    out.append(bin.begin(), bin.end());
  }
  return out;
}

const char kBase64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
const std::string kDataPrefix = "data:application/octet-stream;base64,";

std::string toBase64(const Bytes& in) {
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    const uint32_t n = uint32_t(in[i]) << 16 | (i + 1 < in.size() ? uint32_t(in[i + 1]) << 8 : 0) |
                       (i + 2 < in.size() ? uint32_t(in[i + 2]) : 0);
    for (size_t k = 0; k < 4; ++k) out += i + k <= in.size() ? kBase64[(n >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

// Characters outside the alphabet are skipped, as a lenient decoder would.
Bytes fromBase64(const std::string& in) {
  Bytes out;
  uint32_t bits = 0;
  int count = 0;
  for (char c : in) {
    const char* at = c ? std::strchr(kBase64, c) : nullptr;
    if (!at) continue;
    bits = bits << 6 | uint32_t(at - kBase64);
    if ((count += 6) >= 8) out.push_back(uint8_t(bits >> (count -= 8)));
  }
  return out;
}

// ---- reading and growing the JSON without assuming its shape --------------------------------

json& arrayMember(json& object, const char* key) {
  json& member = object[key];
  if (!member.is_array()) member = json::array();
  return member;
}

json& objectMember(json& object, const char* key) {
  json& member = object[key];
  if (!member.is_object()) member = json::object();
  return member;
}

size_t countOf(const json& gltf, const char* array) {
  auto it = gltf.find(array);
  return it != gltf.end() && it->is_array() ? it->size() : 0;
}

json* randomObject(json& gltf, const char* array, Rng& rng) {
  auto it = gltf.find(array);
  if (it == gltf.end() || !it->is_array() || it->empty()) return nullptr;
  json& element = (*it)[rng.below(it->size())];
  return element.is_object() ? &element : nullptr;
}

uint64_t unsignedField(const json& object, const char* key) {
  auto it = object.find(key);
  if (it == object.end() || !it->is_number_integer()) return 0;
  return it->is_number_unsigned() ? it->get<uint64_t>() : uint64_t(it->get<int64_t>());
}

// An accessor's element in bytes, as its JSON says (4 where it names no valid type).
size_t elementSize(const json& accessor) {
  static const std::map<std::string, size_t> components = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4},
                                                           {"MAT2", 4},   {"MAT3", 9}, {"MAT4", 16}};
  auto type = accessor.find("type");
  const auto n = type != accessor.end() && type->is_string() ? components.find(type->get<std::string>()) : components.end();
  const uint64_t c = unsignedField(accessor, "componentType");
  const size_t bytes = c == 5120 || c == 5121 ? 1 : c == 5122 || c == 5123 ? 2 : 4;
  return n == components.end() ? 4 : n->second * bytes;
}

// The bytes of buffer `index` where the input itself holds them (a base64 data URI, or the .glb's
// BIN chunk for a first buffer without a URI), changed by `edit`; false where they are elsewhere.
bool editBuffer(Doc& doc, size_t index, Rng& rng, const std::function<void(Bytes&)>& edit) {
  json* buffer = index < countOf(doc.gltf, "buffers") ? &doc.gltf["buffers"][index] : nullptr;
  if (!buffer || !buffer->is_object()) return false;
  size_t size = 0;
  auto uri = buffer->find("uri");
  if (uri != buffer->end() && uri->is_string()) {
    const std::string text = uri->get<std::string>();
    const size_t comma = text.find(";base64,");
    if (text.rfind("data:", 0) != 0 || comma == std::string::npos) return false;
    Bytes bytes = fromBase64(text.substr(comma + 8));
    edit(bytes);
    *uri = text.substr(0, comma + 8) + toBase64(bytes);
    size = bytes.size();
  } else if (doc.glb && index == 0) {
    edit(doc.bin);
    size = doc.bin.size();
  } else {
    return false;
  }
  // The declared length mostly follows; sometimes it is left to disagree with the bytes.
  if (!rng.oneIn(4)) (*buffer)["byteLength"] = size;
  return true;
}

// A new buffer (a data URI) holding `bytes`, and a view of all of it: returns the view's index.
size_t addView(Doc& doc, const Bytes& bytes) {
  json& buffers = arrayMember(doc.gltf, "buffers");
  buffers.push_back({{"byteLength", bytes.size()}, {"uri", kDataPrefix + toBase64(bytes)}});
  json& views = arrayMember(doc.gltf, "bufferViews");
  views.push_back({{"buffer", buffers.size() - 1}, {"byteLength", bytes.size()}});
  return views.size() - 1;
}

// ---- values that find bugs ---------------------------------------------------------------------

// Sizes at the limits of 32 and 64 bits, 2^64 − k (an addition of k or more wraps), counts
// whose arrays are gigabytes, doubles an integer cannot hold, and values of the wrong type.
const std::vector<json>& interestingNumbers() {
  static const std::vector<json> values = [] {
    std::vector<json> v;
    for (int64_t i : std::initializer_list<int64_t>{0, 1, -1, 2, 3, 4, 7, 8, 12, 16, 255, 256, 65535, 65536, 1 << 24,
                                                    1 << 26, 1 << 28, (1 << 28) + 1, INT32_MAX, INT32_MIN,
                                                    std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max()})
      v.push_back(i);
    for (uint64_t u : {uint64_t(1) << 31, (uint64_t(1) << 32) - 1, uint64_t(1) << 32, uint64_t(1) << 53, uint64_t(1) << 63})
      v.push_back(u);
    for (uint64_t k : std::initializer_list<uint64_t>{1, 4, 8, 16, 64, 4096}) v.push_back(uint64_t(0) - k);
    for (double d : {0.5, 1.5, -0.0, 1e308, -1e308, 5e-324, 18446744073709551616.0, 4294967296.5}) v.push_back(d);
    for (const char* s : {"NaN", "Infinity", "-1", "0x10"}) v.push_back(s);
    v.push_back(nullptr);
    v.push_back(true);
    return v;
  }();
  return values;
}

json interestingNumber(Rng& rng, const json& current) {
  if (!current.is_number_integer() || !rng.oneIn(3)) return rng.pick(interestingNumbers());
  // Near the value itself, in unsigned arithmetic (it wraps where the loader's would).
  const uint64_t c = current.is_number_unsigned() ? current.get<uint64_t>() : uint64_t(current.get<int64_t>());
  switch (rng.below(6)) {
  case 0: return c + 1;
  case 1: return c - 1;
  case 2: return c * 2;
  case 3: return c + (uint64_t(1) << 32);
  case 4: return uint64_t(0) - c;
  default: return int64_t(uint64_t(0) - c);
  }
}

// An index into an array of `count`: valid mostly, else just outside it, negative or past an int.
json referenceInto(Rng& rng, size_t count) {
  switch (rng.below(10)) {
  case 0: return -1;
  case 1: return -2;
  case 2: return count;
  case 3: return count + 1;
  case 4: return INT32_MAX;
  case 5: return (uint64_t(1) << 32) + rng.below(std::max<size_t>(count, 1));
  default: return rng.below(std::max<size_t>(count, 1));
  }
}

// The array a numeric member of this name (or inside this parent) refers into.
const char* referencedArray(const std::string& key, const std::string& parentKey) {
  if (parentKey == "attributes" || parentKey == "targets") return "accessors";
  static const std::map<std::string, const char*> arrays = {
      {"buffer", "buffers"},   {"bufferView", "bufferViews"}, {"indices", "accessors"},  {"material", "materials"},
      {"mesh", "meshes"},      {"children", "nodes"},         {"nodes", "nodes"},        {"node", "nodes"},
      {"skin", "skins"},       {"camera", "cameras"},         {"source", "images"},      {"sampler", "samplers"},
      {"index", "textures"},   {"scene", "scenes"},           {"input", "accessors"},    {"output", "accessors"},
      {"joints", "nodes"},     {"skeleton", "nodes"},         {"inverseBindMatrices", "accessors"}};
  auto it = arrays.find(key);
  return it == arrays.end() ? nullptr : it->second;
}

// Members whose values are a closed set: the valid ones and a few just outside.
const std::map<std::string, std::vector<json>>& enumerations() {
  static const std::map<std::string, std::vector<json>> values = {
      {"componentType", {5120, 5121, 5122, 5123, 5124, 5125, 5126, 5130, 0, -1}},
      {"type", {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4", "VEC1", "", "vec3"}},
      {"mode", {0, 1, 2, 3, 4, 5, 6, 7, -1}},
      {"target", {34962, 34963, 0}},
      {"texCoord", {0, 1, 2, -1, 7}},
      {"alphaMode", {"OPAQUE", "MASK", "BLEND", "", "ADD"}},
      {"mimeType", {"image/png", "image/jpeg", "image/webp", "image/ktx2", "text/plain", ""}},
      {"magFilter", {9728, 9729, 0}},
      {"minFilter", {9728, 9729, 9984, 9985, 9986, 9987, 0}},
      {"wrapS", {33071, 33648, 10497, 0}},
      {"wrapT", {33071, 33648, 10497, 0}},
      {"normalized", {true, false}}};
  return values;
}

// URIs that leave the model's folder (its parent holds kSecretName), in the spellings a decoder
// might normalise late: percent-encoded, backslashes, doubled dots, absolute, file: scheme; and
// names that exist in the repository's root, where run.sh runs (tinygltf also looks for a file
// in the working folder).
const std::vector<std::string>& uris() {
  static const std::vector<std::string> values = [] {
    const std::string s = kSecretName, t = kTextureName;
    return std::vector<std::string>{
        "../" + s, "../../" + s, "..%2F" + s, "..%2f" + s, "%2e%2e/" + s, "%2E%2E%2F" + s, "..%5C" + s, "..\\" + s,
        "....//" + s, "./../" + s, "out/../../" + s, "model/../../" + s, "file:../" + s, "/etc/passwd",
        "../../../../../../../../../../../../etc/passwd", "..%2F..%2F..%2F..%2F..%2F..%2F..%2F..%2Fetc%2Fpasswd",
        "file:///etc/passwd", "%2Fetc%2Fpasswd", t, "./" + t, "%74exture.png", "out/../" + t, t + "%00.bin",
        "missing.png", "README.md", "CMakeLists.txt", "", "%", "%zz", "%00", ".", "..", "/", "out", "data:",
        "data:image/png;base64,", "data:application/octet-stream;base64,!!!!", "data:application/octet-stream,AAAA",
        "data:;base64,QUJD", "data:image/png;base64,iVBORw0KGgo="};
  }();
  return values;
}

json uriValue(Rng& rng, const json& current) {
  switch (rng.below(4)) {
  case 0:
    if (current.is_string() && !current.get<std::string>().empty()) {
      // A data URI (or any) cut short, or one character of it spoilt.
      std::string text = current.get<std::string>();
      if (rng.oneIn(2)) text.resize(rng.below(text.size()));
      else text[rng.below(text.size())] = rng.pickOf({'!', '%', '=', '/', '\0'});
      return text;
    }
    return rng.pick(uris());
  case 1: {
    std::string deep;
    for (size_t i = 1 + rng.below(600); i > 0; --i) deep += "../";
    return rng.oneIn(2) ? deep + kSecretName : std::string(1 + rng.below(5000), 'a');
  }
  default: return rng.pick(uris());
  }
}

// ---- the mutations: each changes one thing, false where the input has no place for it -----------

struct Slot {
  json* value;
  std::string key, parentKey; // an array's elements take the array's key ("children": node indices)
};

void collect(json& j, const std::string& key, const std::string& parentKey, int depth, std::vector<Slot>& out) {
  out.push_back({&j, key, parentKey});
  if (depth >= 24) return; // byte mutations can nest deeper than any glTF does
  if (j.is_object())
    for (auto& item : j.items()) collect(item.value(), item.key(), key, depth + 1, out);
  else if (j.is_array())
    for (json& element : j) collect(element, key, parentKey, depth + 1, out);
}

// Drops a member of an object or array, or copies an array element beside itself.
void reshape(json& v, Rng& rng) {
  if (v.empty()) {
    v = rng.pick(interestingNumbers());
  } else if (v.is_array()) {
    const size_t i = rng.below(v.size());
    if (rng.oneIn(2)) v.erase(i);
    else v.insert(v.begin() + std::ptrdiff_t(rng.below(v.size() + 1)), json(v[i]));
  } else {
    v.erase(std::next(v.begin(), std::ptrdiff_t(rng.below(v.size()))));
  }
}

// Any value in the document, changed as its name suggests.
bool mutateValue(Doc& doc, Rng& rng) {
  std::vector<Slot> slots;
  collect(doc.gltf, "", "", 0, slots);
  const Slot& slot = slots[rng.below(slots.size())];
  json& v = *slot.value;
  const auto enumeration = enumerations().find(slot.key);
  const char* array = referencedArray(slot.key, slot.parentKey);
  if (enumeration != enumerations().end() && !rng.oneIn(4)) v = rng.pick(enumeration->second);
  else if (array && v.is_number() && !rng.oneIn(4)) v = referenceInto(rng, countOf(doc.gltf, array));
  else if (slot.key == "uri") v = uriValue(rng, v);
  else if (v.is_primitive() && !v.is_string()) v = interestingNumber(rng, v);
  else if (v.is_string()) v = rng.oneIn(2) ? json(std::string(rng.below(300), 'A')) : rng.pick(interestingNumbers());
  else reshape(v, rng);
  return true;
}

bool mutateAccessor(Doc& doc, Rng& rng) {
  json* a = randomObject(doc.gltf, "accessors", rng);
  if (!a) return false;
  switch (rng.below(6)) {
  case 0: (*a)["count"] = interestingNumber(rng, (*a)["count"]); break;
  case 1:
    // No view: the loader makes `count` zeros, so the count alone sizes its allocations.
    a->erase("bufferView");
    if (!rng.oneIn(3)) (*a)["count"] = uint64_t(1) << (24 + rng.below(5));
    break;
  case 2: (*a)["byteOffset"] = interestingNumber(rng, (*a)["byteOffset"]); break;
  case 3: (*a)["componentType"] = rng.pick(enumerations().at("componentType")); break;
  case 4: (*a)["type"] = rng.pick(enumerations().at("type")); break;
  default: (*a)["bufferView"] = referenceInto(rng, countOf(doc.gltf, "bufferViews")); break;
  }
  return true;
}

bool mutateView(Doc& doc, Rng& rng) {
  json* view = randomObject(doc.gltf, "bufferViews", rng);
  if (!view) return false;
  switch (rng.below(5)) {
  case 0: {
    // 2^64 − k with k inside the view: byteOffset + byteLength wraps to a length that fits.
    const uint64_t length = std::max<uint64_t>(unsignedField(*view, "byteLength"), 1);
    (*view)["byteOffset"] = uint64_t(0) - (1 + rng.below(size_t(std::min<uint64_t>(length, 1 << 20))));
    break;
  }
  case 1: (*view)["byteOffset"] = interestingNumber(rng, (*view)["byteOffset"]); break;
  case 2: (*view)["byteLength"] = interestingNumber(rng, (*view)["byteLength"]); break;
  case 3:
    (*view)["byteStride"] = rng.pickOf<json>({0, 1, 2, 3, 4, 5, 6, 8, 12, 16, 252, 255, 256, uint64_t(1) << 31, -4});
    break;
  default: (*view)["buffer"] = referenceInto(rng, countOf(doc.gltf, "buffers")); break;
  }
  return true;
}

bool mutateUri(Doc& doc, Rng& rng) {
  json* target = randomObject(doc.gltf, rng.oneIn(2) ? "images" : "buffers", rng);
  if (!target) return false;
  (*target)["uri"] = uriValue(rng, (*target)["uri"]);
  if (rng.oneIn(2)) target->erase("bufferView"); // an image with both is invalid: sometimes kept
  return true;
}

// `n` sparse indices stored as `componentType`: −1 (0xFF… in a signed type), the accessor's
// count and its last element, and other values at the edges.
Bytes sparseIndices(Rng& rng, uint64_t componentType, size_t n, uint64_t count) {
  const int size = componentType == 5120 || componentType == 5121 ? 1 : componentType == 5122 || componentType == 5123 ? 2 : 4;
  Bytes out;
  for (size_t i = 0; i < n; ++i) {
    const uint64_t value = rng.pickOf<uint64_t>({uint64_t(0) - 1, count, count - 1, 0, i, 0x80, 0x8000, uint64_t(1) << 31});
    for (int b = 0; b < size; ++b) out.push_back(uint8_t(value >> (8 * b)));
  }
  return out;
}

bool mutateSparse(Doc& doc, Rng& rng) {
  json* a = randomObject(doc.gltf, "accessors", rng);
  if (!a) return false;
  if (a->contains("sparse") && rng.oneIn(3)) {
    a->erase("sparse");
    return true;
  }
  const uint64_t count = unsignedField(*a, "count");
  const size_t n = 1 + rng.below(size_t(std::min<uint64_t>(count, 4)));
  const uint64_t type = rng.pickOf<uint64_t>({5121, 5123, 5125, 5120, 5122, 5126});
  Bytes values(n * elementSize(*a));
  for (uint8_t& b : values) b = uint8_t(rng.below(256));
  const size_t indexView = addView(doc, sparseIndices(rng, type, n, count));
  const size_t valueView = addView(doc, values);
  (*a)["sparse"] = {{"count", rng.oneIn(4) ? interestingNumber(rng, n) : json(n)},
                    {"indices", {{"bufferView", indexView}, {"componentType", type}}},
                    {"values", {{"bufferView", valueView}}}};
  return true;
}

bool mutateNodes(Doc& doc, Rng& rng) {
  json& nodes = arrayMember(doc.gltf, "nodes");
  if (nodes.empty()) nodes.push_back(json::object());
  const size_t i = rng.below(nodes.size());
  if (!nodes[i].is_object()) nodes[i] = json::object();
  switch (rng.below(4)) {
  case 0:
    // A cycle: the node itself or any other (an ancestor, some of the time) as a child.
    arrayMember(nodes[i], "children").push_back(rng.oneIn(2) ? i : rng.below(nodes.size()));
    break;
  case 1: {
    // A chain as deep as the loader's limit and past it, ending in a mesh.
    const size_t depth = rng.pickOf<size_t>({2, 100, 255, 256, 257, 300});
    const size_t first = nodes.size();
    for (size_t k = 1; k < depth; ++k) nodes.push_back({{"children", json::array({first + k})}});
    nodes.push_back({{"mesh", referenceInto(rng, countOf(doc.gltf, "meshes"))}});
    arrayMember(nodes[i], "children").push_back(first);
    break;
  }
  case 2: {
    const char* key = rng.pickOf({"matrix", "translation", "rotation", "scale"});
    const size_t size = std::strcmp(key, "matrix") == 0 ? 16 : std::strcmp(key, "rotation") == 0 ? 4 : 3;
    json values = json::array();
    for (size_t k = 0; k < size; ++k) values.push_back(rng.oneIn(2) ? json(k % 5 == 0 ? 1 : 0) : rng.pick(interestingNumbers()));
    nodes[i][key] = values;
    break;
  }
  default: nodes[i]["mesh"] = referenceInto(rng, countOf(doc.gltf, "meshes")); break;
  }
  return true;
}

// An image in a buffer view (an existing one, or a new one with a crafted range), mostly used
// by a material so that the loader decodes it.
bool mutateImage(Doc& doc, Rng& rng) {
  json& images = arrayMember(doc.gltf, "images");
  if (images.empty() || rng.oneIn(4)) images.push_back(json::object());
  const size_t i = rng.below(images.size());
  json& image = images[i];
  if (!image.is_object()) image = json::object();
  if (!rng.oneIn(4)) image.erase("uri");
  image["mimeType"] = "image/png";
  if (rng.oneIn(2)) {
    image["bufferView"] = referenceInto(rng, countOf(doc.gltf, "bufferViews"));
  } else {
    const json offset = rng.oneIn(2) ? json(uint64_t(0) - (1 + rng.below(64))) : rng.pick(interestingNumbers());
    json& views = arrayMember(doc.gltf, "bufferViews");
    views.push_back({{"buffer", rng.below(std::max<size_t>(countOf(doc.gltf, "buffers"), 1))},
                     {"byteOffset", offset},
                     {"byteLength", rng.oneIn(2) ? json(1 + rng.below(256)) : rng.pick(interestingNumbers())}});
    image["bufferView"] = views.size() - 1;
  }
  if (!rng.oneIn(3)) {
    json& textures = arrayMember(doc.gltf, "textures");
    textures.push_back({{"source", i}});
    json& materials = arrayMember(doc.gltf, "materials");
    if (materials.empty()) materials.push_back(json::object());
    json& material = materials[rng.below(materials.size())];
    if (!material.is_object()) material = json::object();
    material["normalTexture"] = {{"index", textures.size() - 1}};
  }
  return true;
}

bool mutateMaterial(Doc& doc, Rng& rng) {
  json& materials = arrayMember(doc.gltf, "materials");
  if (materials.empty() || rng.oneIn(4)) materials.push_back(json::object());
  json& m = materials[rng.below(materials.size())];
  if (!m.is_object()) m = json::object();
  json info = {{"index", referenceInto(rng, countOf(doc.gltf, "textures"))}};
  if (rng.oneIn(2)) info["texCoord"] = rng.pick(enumerations().at("texCoord"));
  switch (rng.below(6)) {
  case 0: m["normalTexture"] = info; break;
  case 1: m["occlusionTexture"] = info; break;
  case 2: m["emissiveTexture"] = info; break;
  case 3: objectMember(m, "pbrMetallicRoughness")["baseColorTexture"] = info; break;
  case 4: objectMember(m, "pbrMetallicRoughness")["metallicRoughnessTexture"] = info; break;
  default:
    // vkdemo's own relief texture (core/gltf/gltf_loader.h kHeightExtrasKey).
    objectMember(m, "extras")["vkdemo_height"] = {{"index", info["index"]}, {"scale", interestingNumber(rng, 0.1)}};
    break;
  }
  if (rng.oneIn(3)) {
    json texture = {{"source", referenceInto(rng, countOf(doc.gltf, "images"))}};
    if (rng.oneIn(2)) texture["sampler"] = referenceInto(rng, countOf(doc.gltf, "samplers"));
    arrayMember(doc.gltf, "textures").push_back(texture);
  }
  return true;
}

bool mutatePrimitive(Doc& doc, Rng& rng) {
  json* mesh = randomObject(doc.gltf, "meshes", rng);
  if (!mesh) return false;
  json& primitives = arrayMember(*mesh, "primitives");
  if (primitives.empty()) primitives.push_back(json::object());
  json& p = primitives[rng.below(primitives.size())];
  if (!p.is_object()) p = json::object();
  const size_t accessors = countOf(doc.gltf, "accessors");
  switch (rng.below(5)) {
  case 0: {
    // Attributes the rewriters copy without reading them as numbers (tangents' gather).
    const char* name = rng.pickOf({"TEXCOORD_1", "COLOR_0", "JOINTS_0", "WEIGHTS_0", "_CUSTOM", "TEXCOORD_5", "TANGENT",
                                   "NORMAL", "TEXCOORD_0", "POSITION"});
    objectMember(p, "attributes")[name] = referenceInto(rng, accessors);
    break;
  }
  case 1: {
    const char* name = rng.pickOf({"POSITION", "NORMAL", "TANGENT", "TEXCOORD_0"});
    arrayMember(p, "targets").push_back({{name, referenceInto(rng, accessors)}});
    break;
  }
  case 2: p["mode"] = rng.pick(enumerations().at("mode")); break;
  case 3: p["material"] = referenceInto(rng, countOf(doc.gltf, "materials")); break;
  default:
    if (rng.oneIn(3)) p.erase("indices");
    else p["indices"] = referenceInto(rng, accessors);
    break;
  }
  return true;
}

// Where buffer `index`'s views start: the bytes worth changing (indices, sparse indices).
std::vector<size_t> viewStarts(const json& gltf, size_t index, size_t size) {
  std::vector<size_t> starts;
  if (auto views = gltf.find("bufferViews"); views != gltf.end() && views->is_array())
    for (const json& v : *views)
      if (v.is_object() && unsignedField(v, "buffer") == index && unsignedField(v, "byteOffset") < size)
        starts.push_back(size_t(unsignedField(v, "byteOffset")));
  return starts;
}

bool mutateBytes(Doc& doc, Rng& rng) {
  const size_t buffers = countOf(doc.gltf, "buffers");
  if (buffers == 0) return false;
  const size_t index = rng.below(buffers);
  return editBuffer(doc, index, rng, [&](Bytes& b) {
    switch (rng.below(4)) {
    case 0: {
      if (b.empty()) return;
      const std::vector<size_t> starts = viewStarts(doc.gltf, index, b.size());
      const size_t at = !starts.empty() && rng.oneIn(2) ? rng.pick(starts) : rng.below(b.size());
      const uint64_t value = rng.pickOf<uint64_t>({0xFFFFFFFF, 0x80, 0x7F, 0, 1, 0x7FFFFFFF, 0x80000000, 0x8000, 0xFFFF,
                                                   0x7FC00000, 0x7F800000, 0xFF800000, 0x7F7FFFFF});
      const size_t width = std::min<size_t>(rng.pickOf<size_t>({1, 2, 4}), b.size() - at);
      for (size_t k = 0; k < width; ++k) b[at + k] = uint8_t(value >> (8 * k));
      break;
    }
    case 1: {
      const size_t size = b.size();
      b.resize(2 * size + 64);
      b.resize(LLVMFuzzerMutate(b.data(), size, b.size()));
      break;
    }
    case 2: b.resize(rng.below(b.size() + 1)); break;
    default: b.resize(b.size() + 1 + rng.below(64), uint8_t(rng.below(256))); break;
    }
  });
}

// .glb ⇄ .gltf: buffer 0's bytes move between the BIN chunk and a data URI.
bool switchContainer(Doc& doc, Rng&) {
  json* first = countOf(doc.gltf, "buffers") ? &doc.gltf["buffers"][0] : nullptr;
  if (first && !first->is_object()) first = nullptr;
  if (doc.glb) {
    if (first && !first->contains("uri") && !doc.bin.empty()) (*first)["uri"] = kDataPrefix + toBase64(doc.bin);
    doc.bin.clear();
  } else if (first && first->contains("uri") && (*first)["uri"].is_string()) {
    const std::string uri = (*first)["uri"].get<std::string>();
    const size_t comma = uri.find(";base64,");
    if (uri.rfind("data:", 0) == 0 && comma != std::string::npos) {
      doc.bin = fromBase64(uri.substr(comma + 8));
      first->erase("uri");
    }
  }
  doc.glb = !doc.glb;
  return true;
}

using Mutation = bool (*)(Doc&, Rng&);

// By weight: any value most often, then the places the loader's range checks are.
const std::vector<Mutation>& mutations() {
  static const std::vector<Mutation> table = [] {
    std::vector<Mutation> t;
    for (auto [m, weight] : std::initializer_list<std::pair<Mutation, int>>{
             {mutateValue, 6}, {mutateAccessor, 3}, {mutateView, 3}, {mutateBytes, 3}, {mutateUri, 2}, {mutateSparse, 2},
             {mutateNodes, 2}, {mutateImage, 2}, {mutateMaterial, 2}, {mutatePrimitive, 2}, {switchContainer, 1}})
      t.insert(t.end(), size_t(weight), m);
    return t;
  }();
  return table;
}

size_t copyOut(const std::string& bytes, uint8_t* out, size_t maxSize) {
  if (bytes.size() > maxSize) return 0;
  std::memcpy(out, bytes.data(), bytes.size());
  return bytes.size();
}

} // namespace

size_t mutateGltf(uint8_t* data, size_t size, size_t maxSize, unsigned seed) {
  Rng rng{std::mt19937_64(seed)};
  // libFuzzer's byte mutations for what does not decode, and sometimes anyway: they damage
  // the syntax and the .glb container, which the loader must refuse too.
  const std::optional<Doc> doc = rng.oneIn(8) ? std::nullopt : decode(data, size);
  for (int attempt = 0; doc && attempt < 4; ++attempt) {
    Doc mutated = *doc;
    try {
      bool changed = false;
      for (size_t n = 1 + rng.below(3); n > 0; --n) changed |= rng.pick(mutations())(mutated, rng);
      // Too large for libFuzzer's current limit: another try, from the original.
      if (const size_t written = changed ? copyOut(encode(mutated), data, maxSize) : 0) return written;
    } catch (const json::exception&) {
      // A shape no mutation expected (a string where an object was): another try.
    }
  }
  return LLVMFuzzerMutate(data, size, maxSize);
}

// One element of one of `b`'s top-level arrays (an accessor, a node, a buffer...) into `a`'s
// array of that name, appended or in place of one.
size_t crossOverGltf(const uint8_t* a, size_t aSize, const uint8_t* b, size_t bSize, uint8_t* out, size_t maxOut,
                     unsigned seed) {
  Rng rng{std::mt19937_64(seed)};
  std::optional<Doc> into = decode(a, aSize);
  const std::optional<Doc> from = decode(b, bSize);
  if (!into || !from) return 0;
  std::vector<std::string> arrays;
  for (const auto& item : from->gltf.items())
    if (item.value().is_array() && !item.value().empty()) arrays.push_back(item.key());
  if (arrays.empty()) return 0;
  try {
    const std::string& key = rng.pick(arrays);
    const json& source = from->gltf.at(key);
    const json& element = source[rng.below(source.size())];
    json& target = arrayMember(into->gltf, key.c_str());
    if (!target.empty() && rng.oneIn(2)) target[rng.below(target.size())] = element;
    else target.push_back(element);
    return copyOut(encode(*into), out, maxOut);
  } catch (const json::exception&) {
    return 0;
  }
}

} // namespace vkdemo::fuzz
