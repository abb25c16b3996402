// The structure-aware mutator of fuzz_gltf_struct: an input (.gltf JSON with its buffers as
// base64 data URIs, or a .glb) is decoded into its JSON and buffer bytes, changed where the
// loader's checks are (sizes and offsets near 2^32 and 2^64, counts, types, indices between
// objects, URIs that leave the model's folder, sparse blocks, node graphs, images in buffer
// views, texture references) and encoded again. Inputs that do not decode get libFuzzer's own
// byte mutations.
#pragma once
#include <cstddef>
#include <cstdint>

namespace vkdemo::fuzz {

// The files the harness puts beside and above the model, for the mutated URIs to reach: a
// texture in the model's folder, and the secret in its parent, which no load may open.
inline constexpr const char* kTextureName = "texture.png";
inline constexpr const char* kSecretName = "secret.png";

// LLVMFuzzerCustomMutator and LLVMFuzzerCustomCrossOver's contracts.
size_t mutateGltf(uint8_t* data, size_t size, size_t maxSize, unsigned seed);
size_t crossOverGltf(const uint8_t* a, size_t aSize, const uint8_t* b, size_t bSize, uint8_t* out, size_t maxOut,
                     unsigned seed);

} // namespace vkdemo::fuzz
