// Private helpers of the reader: opening a file with OpenImageIO and checking its header.
#pragma once

#include <memory>
#include <string>

#include <OpenImageIO/imageio.h>

#include <sunshift/core/status.h>
#include <sunshift/io/image_info.h>
#include <sunshift/io/settings.h>

namespace sunshift::io::detail {

/// One line from an OpenImageIO error text (which may hold several lines and repeats).
std::string one_line(const std::string& text);

/// Open `path`, fill `info` from the header and check the size against `settings` before any
/// pixel is decoded. On success `input` is open at subimage 0.
Status open_input(const std::string& path, const ReadSettings& settings, ImageInfo& info,
                  std::unique_ptr<OIIO::ImageInput>& input);

/// True when a JPEG byte stream runs from SOI to EOI: the marker segments are walked and the
/// entropy-coded data scanned for the next marker, as a decoder does. A truncated file ends
/// before EOI. (libjpeg only warns about that and pads with grey, and OpenImageIO passes the
/// grey image on as a success.)
bool jpeg_stream_complete(const std::string& path);

/// True when a PNG file's chunks run whole up to IEND (libpng reports a truncated file too,
/// but prints to stderr on its own; this check refuses it first, with one clear line).
bool png_stream_complete(const std::string& path);

}  // namespace sunshift::io::detail
