#pragma once
// Internal to importers/ and exporter/: tinygltf's header with the warnings it trips under the
// project's flags silenced, so every user includes it the same way (.cpp files and internal
// headers only; tinygltf's types stay out of the public headers).

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <tiny_gltf.h>
#pragma GCC diagnostic pop
