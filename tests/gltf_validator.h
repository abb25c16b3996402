// The Khronos glTF-Validator (tools/validate-gltf.js, installed by scripts/install-deps.sh) on
// the files the tests write.
#pragma once
#include "test_util.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace vkdemo::test {

struct Validation {
  int exitCode = -1;
  std::string output;
};

// The validator on `path`. A missing node or validator fails the calling test: a validation
// that cannot run has not passed.
inline Validation validate(const std::string& path) {
  Validation v;
  const std::string node = VKDEMO_NODE;
  if (node.empty() || node.find("NOTFOUND") != std::string::npos) {
    ADD_FAILURE() << "node is not installed, so the glTF-Validator cannot run: run scripts/install-deps.sh";
    return v;
  }
  const std::string command = shellQuote(node) + " " + shellQuote(VKDEMO_GLTF_VALIDATOR) + " " + shellQuote(path) + " 2>&1";
  FILE* p = popen(command.c_str(), "r");
  if (!p) {
    ADD_FAILURE() << "cannot run " << command;
    return v;
  }
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) v.output.append(buf, n);
  const int status = pclose(p);
  v.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (v.exitCode == 2) ADD_FAILURE() << "the glTF-Validator cannot run (run scripts/install-deps.sh): " << v.output;
  return v;
}

inline void expectValid(const std::string& path) {
  const Validation v = validate(path);
  EXPECT_EQ(v.exitCode, 0) << v.output;
  EXPECT_NE(v.output.find(": 0 errors"), std::string::npos) << v.output;
}

} // namespace vkdemo::test
