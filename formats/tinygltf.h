// tinygltf with the configuration aobake compiles it with (formats/tinygltf_impl.cpp): no image
// decoding (AO baking needs geometry only) and no loading of external images.
#pragma once
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_USE_CPP14
#include <tiny_gltf.h>
