// The render modes, in one list: each one's name as the command line and the files spell it, and
// its number, which is the shaders' MODE_* (shared.h; the scene pipelines' MODE specialisation
// constant). Pure C++: the renderer draws them, the command line parses them.
#pragma once
#include "shared.h"

#include <iterator>
#include <optional>
#include <string>

namespace vkdemo {

enum class RenderMode {
  Diffuse = MODE_DIFFUSE,
  Normal = MODE_NORMAL,
  Bump = MODE_BUMP,
  Parallax = MODE_PARALLAX,
  Steep = MODE_STEEP,
  Pom = MODE_POM,
  Displacement = MODE_DISPLACEMENT,
};

struct RenderModeName {
  RenderMode mode;
  const char* name;
};

inline constexpr RenderModeName kRenderModes[] = {
    {RenderMode::Diffuse, "diffuse"},   {RenderMode::Normal, "normal"}, {RenderMode::Bump, "bump"},
    {RenderMode::Parallax, "parallax"}, {RenderMode::Steep, "steep"},   {RenderMode::Pom, "pom"},
    {RenderMode::Displacement, "displacement"},
};
constexpr int kRenderModeCount = int(std::size(kRenderModes));

namespace detail {
constexpr bool modesAreNumberedInOrder() {
  for (int i = 0; i < kRenderModeCount; ++i)
    if (int(kRenderModes[i].mode) != i) return false;
  return true;
}
} // namespace detail
// Code walks the modes as RenderMode(0) ... RenderMode(kRenderModeCount − 1), and the shaders
// number them MODE_DIFFUSE ... MODE_DISPLACEMENT: the list must be those numbers, in order, all of them.
static_assert(detail::modesAreNumberedInOrder(), "kRenderModes must list the modes in MODE_* order");
static_assert(kRenderModeCount == MODE_DISPLACEMENT + 1, "a MODE_* of shared.h has no RenderMode, or one too many");

inline const char* toString(RenderMode mode) {
  const int i = int(mode);
  return i >= 0 && i < kRenderModeCount ? kRenderModes[i].name : "?";
}

// The mode of that name; nothing for any other name ("compare" is a figure of several modes, not one).
inline std::optional<RenderMode> renderModeNamed(const std::string& name) {
  for (const RenderModeName& m : kRenderModes)
    if (name == m.name) return m.mode;
  return std::nullopt;
}

// "diffuse, normal, ..., displacement": for messages and help.
inline std::string renderModeNames() {
  std::string names;
  for (const RenderModeName& m : kRenderModes) names += (names.empty() ? "" : ", ") + std::string(m.name);
  return names;
}

} // namespace vkdemo
