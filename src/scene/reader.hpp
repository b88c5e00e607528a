// Reading and validating a scene: TOML file plus `--set key=value` overrides -> Scene (SI).
//
// Every key is declared by the reader as it is read, so an unknown key is reported with the keys
// that its section allows. Each failure throws SceneError with one message naming the place
// (file:line:column, or the --set override), the key, the value and what is allowed.
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "scene/scene.hpp"

namespace granflow::scene {

// Reads a scene file and applies overrides ("key=value", value in TOML syntax; a bare word is
// taken as a string).
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});

// The same from text in memory; source_name stands in for the file name in messages.
Scene parse_scene(std::string_view text, const std::string& source_name,
                  const std::vector<std::string>& overrides = {});

// The resolved scene in SI as a TOML table (the summary writes it as JSON).
toml::table to_table(const Scene& scene);

}  // namespace granflow::scene
