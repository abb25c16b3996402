// What every command that renders does first (render, --window, compare-report, bench render):
// the scene a request names, framed by a camera, with the relief depth to draw it at; and, for
// --height auto, heights integrated from the scene's own normal maps.
#pragma once
#include "core/gltf/gltf_loader.h"
#include "core/scene/environment.h"
#include "core/scene/scene.h"
#include "core/scene/view.h"
#include "gpu/context.h"

#include <optional>
#include <string>

namespace vkdemo {

struct SceneRequest {
  std::string model;       // glTF file; empty: the built-in scene
  std::string heightFile;  // a model's height image, in its normal texture's uv space; kAutoHeights: integrated
  std::string environment; // equirectangular EXR/HDR; empty: the built-in sky
  bool withEnvironment = true;
  TangentMethod tangents = TangentMethod::MikkTSpace; // for models without TANGENT
  int textureSize = 1024;  // texels per side of the built-in scene's procedural material
  uint64_t maxBytes = 0;   // what a model may make the loader allocate; 0: half of memory
  // The built-in scene is drawn from `view` as it is. A model keeps the camera angles, the
  // distance and the light where they were given, and is framed by its bounds otherwise.
  ViewSettings view;
  bool cameraAnglesGiven = false, cameraDistanceGiven = false, lightGiven = false;
  float reliefDepth = kBuiltinReliefDepth; // the built-in scene's, or a model's where given
  bool reliefDepthGiven = false;
};

constexpr const char* kAutoHeights = "auto";

struct PreparedScene {
  std::string model; // the request's, for messages
  Scene scene;
  EnvironmentImage environment; // empty unless the request asked for it
  ViewSettings view;
  // Given, else the file's own (`vkdemo bake --gltf`), else 2% of the model's radius; with
  // kAutoHeights, what heightsFromNormalMaps finds.
  float reliefDepth = kBuiltinReliefDepth;
  // Models only: what the loader found, and the whole load's wall time.
  std::optional<GltfLoadReport> load;
  double loadMs = 0.0;
};

// Throws InputError (or the loader's) naming the file on a bad model, height image or environment.
PreparedScene prepareScene(const SceneRequest& request);
// The request's environment image: the file, or the built-in sky.
EnvironmentImage environmentImage(const std::string& file);

// Whether every drawn material has heights (given, or to come from its normal map with kAutoHeights).
bool sceneHasRelief(const Scene& scene, bool autoHeights);

// kAutoHeights: every normal texture's heights by least-squares integration on the GPU (the pass
// of `vkdemo heights`), and the relief depth they imply, into prepared.reliefDepth unless
// `keepDepth`. Returns the GPU time of the solves.
double heightsFromNormalMaps(const Context& ctx, PreparedScene& prepared, bool keepDepth);

} // namespace vkdemo
