#pragma once
// Textures an MTL asks for that phonglab makes on the host from decoded images, so that both renderers draw
// them through the paths they already have (docs/scenes.md, "OBJ and MTL"): a bump map's heights become a
// normal map, and a map_d becomes the base color texture's alpha.
#include "core/image.h"

#include <string>

namespace pl {

// The value a scalar map takes from each texel (MTL's -imfchan r|g|b|m|l). Matte, the default of every map
// but bump, is the alpha where the image has any below 255 and the luminance where it is opaque: greyscale
// maps carry their value in the grey, not in an alpha channel.
enum class Channel { Red, Green, Blue, Matte, Luminance };
Channel channelFromImfchan(char imfchan); // an unknown letter is Matte

// How high the brightest height of a bump map lies above the darkest, in units of the texture's coordinates
// (a texture that spans one unit rises 1/64 of it), before -bm scales it: the same map at two resolutions
// gives the same relief.
constexpr double kBumpHeightPerUnit = 1.0 / 64.0;

// A tangent-space normal map (linear, glTF's convention: red right, green up the image) of the slopes of
// the heights: n = normalize(-h * dH/du, -h * dH/dv_up, 1) for h = strength * kBumpHeightPerUnit, by central
// differences that wrap around the edges, or repeat the edge texel where `clamp`.
Rgba8Image normalsFromHeights(const Rgba8Image& heights, Channel channel, double strength, bool clamp);

// Whether a "height" map is in fact a normal map, as Blender's OBJ exporter writes its normal maps under
// map_Bump: a color image whose mean texel is blue well above its red and green.
bool looksLikeNormalMap(const Rgba8Image& image);

// A normal map with its x and y scaled and each normal made unit again (-bm on a normal map).
Rgba8Image scaledNormals(const Rgba8Image& normals, double scale);

// `color` (white where null) with the alpha of `alpha`'s channel, resampled bilinearly onto color's texels
// where the sizes differ.
Rgba8Image withAlphaFrom(const Rgba8Image* color, const Rgba8Image& alpha, Channel channel);

} // namespace pl
