#include "render/image.hpp"

#include <unistd.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkRenderWindow.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <system_error>
#include <unordered_set>

#include "render/render.hpp"

namespace sph::render {

PixelStats pixel_stats(const Image& image) {
  PixelStats s;
  const std::size_t n =
      static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  if (n == 0) {
    s.all_black = true;
    return s;
  }
  const auto bg = image.at(0, 0);
  double sum = 0.0, sum2 = 0.0;
  std::size_t fg = 0;
  bool black = true;
  std::unordered_set<std::uint32_t> colours;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = &image.rgb[3 * i];
    for (int c = 0; c < 3; ++c) {
      sum += p[c];
      sum2 += static_cast<double>(p[c]) * p[c];
    }
    if (p[0] != bg[0] || p[1] != bg[1] || p[2] != bg[2]) ++fg;
    if (p[0] != 0 || p[1] != 0 || p[2] != 0) black = false;
    if (colours.size() < 4096)
      colours.insert((std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2]);
  }
  const double count = 3.0 * static_cast<double>(n);
  s.mean = sum / count;
  s.stddev = std::sqrt(std::max(0.0, sum2 / count - s.mean * s.mean));
  s.foreground = static_cast<double>(fg) / static_cast<double>(n);
  s.distinct = colours.size();
  s.all_black = black;
  return s;
}

bool is_blank(const PixelStats& stats, double min_foreground) {
  return stats.all_black || stats.distinct < 2 || stats.stddev < 1.0 ||
         stats.foreground < min_foreground;
}

Difference compare(const Image& a, const Image& b, int channel_threshold) {
  Difference d;
  if (a.width != b.width || a.height != b.height || a.rgb.size() != b.rgb.size()) return d;
  d.same_size = true;
  const std::size_t n = static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.height);
  std::size_t bad = 0;
  double sum = 0.0;
  int max_channel = 0;
  for (std::size_t i = 0; i < n; ++i) {
    int pixel_max = 0;
    for (int c = 0; c < 3; ++c) {
      const int diff = std::abs(int{a.rgb[3 * i + c]} - int{b.rgb[3 * i + c]});
      sum += diff;
      pixel_max = std::max(pixel_max, diff);
    }
    if (pixel_max > channel_threshold) ++bad;
    max_channel = std::max(max_channel, pixel_max);
  }
  d.bad_fraction = n ? static_cast<double>(bad) / static_cast<double>(n) : 0.0;
  d.mean_abs = n ? sum / (3.0 * static_cast<double>(n)) : 0.0;
  d.max_channel = max_channel;
  return d;
}

bool within(const Difference& d, const Tolerance& tol) {
  return d.same_size && d.bad_fraction <= tol.max_bad_fraction && d.mean_abs <= tol.max_mean_abs;
}

Image difference_image(const Image& a, const Image& b, int channel_threshold) {
  Image out = a;
  if (a.rgb.size() != b.rgb.size()) return out;
  for (std::size_t i = 0; i + 2 < a.rgb.size(); i += 3) {
    int diff = 0;
    for (int c = 0; c < 3; ++c)
      diff = std::max(diff, std::abs(int{a.rgb[i + c]} - int{b.rgb[i + c]}));
    if (diff > channel_threshold) {
      out.rgb[i] = 230, out.rgb[i + 1] = 0, out.rgb[i + 2] = 0;
    } else {
      const int grey = (a.rgb[i] + a.rgb[i + 1] + a.rgb[i + 2]) / 3;
      for (int c = 0; c < 3; ++c) out.rgb[i + c] = static_cast<std::uint8_t>(200 + grey * 55 / 255);
    }
  }
  return out;
}

std::string describe(const Difference& d) {
  if (!d.same_size) return "image sizes differ";
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.4f %% of pixels differ, mean |diff| %.3f/255, max %d",
                100.0 * d.bad_fraction, d.mean_abs, d.max_channel);
  return buf;
}

namespace {

Image from_vtk(vtkImageData* data) {
  Image img;
  int dims[3];
  data->GetDimensions(dims);
  img.width = dims[0];
  img.height = dims[1];
  vtkDataArray* scalars = data->GetPointData()->GetScalars();
  if (scalars == nullptr || img.width <= 0 || img.height <= 0) {
    throw RenderError("sph::render: image has no pixel data");
  }
  const int nc = scalars->GetNumberOfComponents();
  auto* bytes = vtkUnsignedCharArray::SafeDownCast(scalars);
  if (bytes == nullptr) throw RenderError("sph::render: image is not 8-bit");
  img.rgb.resize(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) * 3);
  const unsigned char* src = bytes->GetPointer(0);
  for (int y = 0; y < img.height; ++y) {
    const int vy = img.height - 1 - y;  // VTK rows go bottom-up
    for (int x = 0; x < img.width; ++x) {
      const unsigned char* p = src + (static_cast<std::size_t>(vy) * img.width + x) * nc;
      std::uint8_t* q = &img.rgb[(static_cast<std::size_t>(y) * img.width + x) * 3];
      if (nc >= 3) {
        q[0] = p[0], q[1] = p[1], q[2] = p[2];
      } else {
        q[0] = q[1] = q[2] = p[0];
      }
    }
  }
  return img;
}

}  // namespace

Image capture(vtkRenderWindow* window) {
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->ShouldRerenderOff();
  grab->Update();
  return from_vtk(grab->GetOutput());
}

Image read_png(const std::filesystem::path& png) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(png, ec)) {
    throw RenderError("sph::render: no such PNG file: " + png.string());
  }
  vtkNew<vtkPNGReader> reader;
  if (!reader->CanReadFile(png.c_str())) {
    throw RenderError("sph::render: not a readable PNG file: " + png.string());
  }
  reader->SetFileName(png.c_str());
  reader->Update();
  return from_vtk(reader->GetOutput());
}

void write_png_atomic(const Image& image, const std::filesystem::path& png) {
  if (image.width <= 0 || image.height <= 0) throw RenderError("sph::render: empty image");
  const std::filesystem::path dir = png.parent_path();
  std::error_code ec;
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  vtkNew<vtkImageData> data;
  data->SetDimensions(image.width, image.height, 1);
  data->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* dst = static_cast<unsigned char*>(data->GetScalarPointer());
  for (int y = 0; y < image.height; ++y) {
    const int vy = image.height - 1 - y;
    std::copy_n(&image.rgb[static_cast<std::size_t>(y) * image.width * 3],
                static_cast<std::size_t>(image.width) * 3,
                dst + static_cast<std::size_t>(vy) * image.width * 3);
  }
  std::filesystem::path tmp = png;
  tmp += ".tmp-" + std::to_string(::getpid());
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputData(data);
  writer->SetFileName(tmp.c_str());
  writer->SetCompressionLevel(4);
  writer->Write();
  if (writer->GetErrorCode() != 0 || !std::filesystem::is_regular_file(tmp, ec)) {
    std::filesystem::remove(tmp, ec);
    throw RenderError("sph::render: cannot write PNG " + tmp.string());
  }
  std::filesystem::rename(tmp, png, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw RenderError("sph::render: cannot rename " + tmp.string() + " to " + png.string() + ": " +
                      ec.message());
  }
}

}  // namespace sph::render
