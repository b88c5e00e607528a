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

// Every error of a scene file, not only the first: the unknown keys (in the file's order), then
// the other errors, the first as load_scene throws it, then those found after setting each
// erroneous key aside (its default taken; a later one may follow from that default). load_scene
// throws the unknown keys, all of them in one error, before any other error. Both empty: none.
struct SceneErrors {
    std::vector<SceneError> unknown;
    std::vector<SceneError> errors;
};
SceneErrors scene_errors(const std::string& path, const std::vector<std::string>& overrides = {});

// The resolved scene in SI as a TOML table (the summary writes it as JSON).
toml::table to_table(const Scene& scene);

}  // namespace granflow::scene
