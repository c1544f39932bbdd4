#include "bake/runtime/exr_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

#include <IexBaseExc.h>
#include <ImathBox.h>
#include <ImfAttribute.h>
#include <ImfChannelList.h>
#include <ImfDoubleAttribute.h>
#include <ImfFloatAttribute.h>
#include <ImfFloatVectorAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>
#include <ImfMatrixAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
#include <ImfStringAttribute.h>
#include <ImfTileDescriptionAttribute.h>
#include <ImfVecAttribute.h>
#include <ImfVersion.h>
#include <ImfXdr.h>

#include "bake/runtime/errors.h"
#include "bake/runtime/file_io.h"

// OpenEXR has no 3D box attribute type; aobake registers "box3f" (six floats: min xyz, max xyz, the
// layout of Box2f extended to 3D). Readers that do not know it keep it as an opaque attribute.
OPENEXR_IMF_INTERNAL_NAMESPACE_HEADER_ENTER
using Box3fAttribute = TypedAttribute<IMATH_NAMESPACE::Box3f>;
template <>
const char* Box3fAttribute::staticTypeName() {
  return "box3f";
}
template <>
void Box3fAttribute::writeValueTo(OPENEXR_IMF_INTERNAL_NAMESPACE::OStream& os, int) const {
  Xdr::write<StreamIO>(os, _value.min.x);
  Xdr::write<StreamIO>(os, _value.min.y);
  Xdr::write<StreamIO>(os, _value.min.z);
  Xdr::write<StreamIO>(os, _value.max.x);
  Xdr::write<StreamIO>(os, _value.max.y);
  Xdr::write<StreamIO>(os, _value.max.z);
}
template <>
void Box3fAttribute::readValueFrom(OPENEXR_IMF_INTERNAL_NAMESPACE::IStream& is, int, int) {
  Xdr::read<StreamIO>(is, _value.min.x);
  Xdr::read<StreamIO>(is, _value.min.y);
  Xdr::read<StreamIO>(is, _value.min.z);
  Xdr::read<StreamIO>(is, _value.max.x);
  Xdr::read<StreamIO>(is, _value.max.y);
  Xdr::read<StreamIO>(is, _value.max.z);
}
template class TypedAttribute<IMATH_NAMESPACE::Box3f>;
OPENEXR_IMF_INTERNAL_NAMESPACE_HEADER_EXIT

namespace fs = std::filesystem;

namespace aobake {
namespace {

void registerTypes() {
  static bool done = [] {
    if (!Imf::Attribute::knownType("box3f")) Imf::Box3fAttribute::registerAttributeType();
    return true;
  }();
  (void)done;
}

}  // namespace

const std::vector<float>* ExrImage::plane(const std::string& name) const {
  for (size_t i = 0; i < channels.size(); ++i)
    if (channels[i] == name) return &planes[i];
  return nullptr;
}

const ExrAttribute* ExrImage::attribute(const std::string& name) const {
  for (const auto& a : attributes)
    if (a.name == name) return &a;
  return nullptr;
}

void ExrImage::set(const std::string& name, ExrValue v) {
  for (auto& a : attributes)
    if (a.name == name) {
      a.value = std::move(v);
      return;
    }
  attributes.push_back({name, std::move(v)});
}

void writeExr(const fs::path& target, const ExrImage& img) {
  registerTypes();
  const size_t n = size_t(img.width) * img.height;
  if (img.channels.size() != img.planes.size()) throw Error(ExitCode::Failure, pathString(target) + ": channel/plane mismatch");
  for (size_t c = 0; c < img.planes.size(); ++c) {
    if (img.planes[c].size() != n) throw Error(ExitCode::Failure, pathString(target) + ": plane size mismatch");
    for (float v : img.planes[c])
      if (!std::isfinite(v))
        throw Error(ExitCode::Failure, pathString(target) + ": channel " + img.channels[c] +
                                           " holds a non-finite value; refusing to write it (a bug: please report it)");
  }
  writeAtomically(target, [&](const fs::path& tmp) {
    try {
      Imf::Header header(img.width, img.height);
      header.compression() = Imf::ZIP_COMPRESSION;
      for (const auto& c : img.channels) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
      for (const auto& a : img.attributes) {
        std::visit(
            [&](const auto& v) {
              using T = std::decay_t<decltype(v)>;
              if constexpr (std::is_same_v<T, std::string>) header.insert(a.name, Imf::StringAttribute(v));
              else if constexpr (std::is_same_v<T, int>) header.insert(a.name, Imf::IntAttribute(v));
              else if constexpr (std::is_same_v<T, float>) header.insert(a.name, Imf::FloatAttribute(v));
              else if constexpr (std::is_same_v<T, double>) header.insert(a.name, Imf::DoubleAttribute(v));
              else if constexpr (std::is_same_v<T, glm::ivec3>) header.insert(a.name, Imf::V3iAttribute(Imath::V3i(v.x, v.y, v.z)));
              else if constexpr (std::is_same_v<T, glm::vec3>) header.insert(a.name, Imf::V3fAttribute(Imath::V3f(v.x, v.y, v.z)));
              else if constexpr (std::is_same_v<T, glm::mat4>) {
                // glm is column-major (m[col][row]); Imath M44f is row-vector convention, x[row][col] with the
                // translation in row 3: Imath's M44f for the same transform is glm's matrix transposed.
                Imath::M44f m;
                for (int r = 0; r < 4; ++r)
                  for (int c = 0; c < 4; ++c) m[r][c] = v[r][c];
                header.insert(a.name, Imf::M44fAttribute(m));
              } else if constexpr (std::is_same_v<T, Box3>)
                header.insert(a.name, Imf::Box3fAttribute(Imath::Box3f(Imath::V3f(v.lo.x, v.lo.y, v.lo.z),
                                                                       Imath::V3f(v.hi.x, v.hi.y, v.hi.z))));
              else if constexpr (std::is_same_v<T, std::vector<float>>)
                header.insert(a.name, Imf::FloatVectorAttribute(v));
            },
            a.value);
      }
      Imf::OutputFile out(tmp.c_str(), header);
      Imf::FrameBuffer fb;
      for (size_t c = 0; c < img.channels.size(); ++c)
        fb.insert(img.channels[c], Imf::Slice(Imf::FLOAT, (char*)img.planes[c].data(), sizeof(float),
                                              sizeof(float) * size_t(img.width)));
      out.setFrameBuffer(fb);
      out.writePixels(img.height);
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw OutputError(pathString(target) + ": cannot write EXR: " + e.what());
    }
  });
}

namespace {

// An OpenEXR input stream over bytes in memory. Reads past the end throw, as a file's would.
class MemoryIStream : public Imf::IStream {
 public:
  MemoryIStream(const std::vector<uint8_t>& bytes, const std::string& name)
      : Imf::IStream(name.c_str()), bytes_(bytes) {}
  bool read(char c[], int n) override {
    if (n < 0 || pos_ > bytes_.size() || uint64_t(n) > bytes_.size() - pos_)
      throw IEX_NAMESPACE::InputExc("Unexpected end of file.");
    if (n > 0) std::memcpy(c, bytes_.data() + pos_, size_t(n));
    pos_ += uint64_t(n);
    return pos_ < bytes_.size();
  }
  uint64_t tellg() override { return pos_; }
  void seekg(uint64_t pos) override { pos_ = pos; }
  void clear() override {}

 private:
  const std::vector<uint8_t>& bytes_;
  uint64_t pos_ = 0;
};

// Bytes of a value OpenEXR reads whatever size the header declares (a wrong size would shift every
// later attribute); -1 where the size varies.
int fixedAttributeSize(const std::string& type) {
  static const std::map<std::string, int> sizes = {
      {"box2i", 16}, {"box2f", 16}, {"box3f", 24}, {"compression", 1}, {"double", 8}, {"envmap", 1},
      {"float", 4}, {"int", 4}, {"lineOrder", 1}, {"m33f", 36}, {"m33d", 72}, {"m44f", 64}, {"m44d", 128},
      {"rational", 8}, {"tiledesc", 9}, {"timecode", 8}, {"keycode", 28}, {"chromaticities", 32},
      {"v2i", 8}, {"v2f", 8}, {"v2d", 16}, {"v3i", 12}, {"v3f", 12}, {"v3d", 24}, {"deepImageState", 1}};
  auto it = sizes.find(type);
  return it == sizes.end() ? -1 : it->second;
}

// Walks the header as OpenEXR will read it and checks what OpenEXR 3.1 would trust: each attribute's
// declared size against the bytes left in the file (it allocates that size, up to 2 GiB, before reading
// the value), and that every value takes exactly its declared size as OpenEXR parses it (fixed-size
// types, channel lists, float vectors, preview images). OpenEXR reads a channel list up to its
// terminating NUL whatever its size says: a list that ends before its size would make OpenEXR parse the
// rest as further attributes, which this walk never checked (one claiming 2 GiB, say).
struct HeaderScan {
  int version = 0;         // the version field (format version and flags)
  uint64_t headerEnd = 0;  // the offset just past the header, where the chunk offset table starts
};

HeaderScan prescanHeader(Imf::IStream& is, uint64_t size, const std::string& name) {
  auto fail = [&](const std::string& what) -> void { throw InputError(name + ": not a readable EXR file: " + what); };
  auto read32 = [&](const char* what) {
    if (is.tellg() + 4 > size) fail(std::string("truncated in the header (") + what + ")");
    unsigned char b[4];
    is.read(reinterpret_cast<char*>(b), 4);
    return uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
  };
  // Names end with a NUL within Name::SIZE (256) bytes, as Xdr::read reads them, and before `end`.
  auto readName = [&](const std::string& what, uint64_t end) {
    std::string s;
    for (;;) {
      if (is.tellg() >= end)
        fail(end == size ? "truncated in the header (" + what + ")" : what + " runs past the attribute's size");
      char c;
      is.read(&c, 1);
      if (c == 0) return s;
      if (s.size() == 255) fail(what + " longer than 255 bytes");
      s += c;
    }
  };
  is.seekg(0);
  if (size < 8) fail("the file has " + std::to_string(size) + " bytes");
  if (read32("magic number") != uint32_t(Imf::MAGIC)) fail("no OpenEXR magic number");
  HeaderScan scan;
  scan.version = int(read32("version"));
  if (Imf::getVersion(scan.version) != Imf::EXR_VERSION)
    fail("format version " + std::to_string(Imf::getVersion(scan.version)) + " (expected 2)");
  if (Imf::isMultiPart(scan.version)) fail("multi-part files are not supported");
  if (Imf::isNonImage(scan.version)) fail("deep files are not supported");
  for (;;) {
    const std::string attr = readName("attribute name", size);
    if (attr.empty()) break;
    const std::string type = readName("attribute type", size);
    const uint32_t len = read32("attribute size");
    const std::string where = "header attribute " + attr + " (" + type + ")";
    const uint64_t at = is.tellg();
    if (len > 0x7fffffffu || len > size - at)
      fail(where + ": its size " + std::to_string(len) + " runs past the end of the file (" +
           std::to_string(size - at) + " bytes left)");
    const int fixed = fixedAttributeSize(type);
    if (fixed >= 0 && len != uint32_t(fixed))
      fail(where + ": size " + std::to_string(len) + ", expected " + std::to_string(fixed));
    if (type == "preview") {
      if (len < 8) fail(where + ": size " + std::to_string(len) + " is too small");
      const uint64_t w = read32("preview"), h = read32("preview");
      if (8 + w * h * 4 != len) fail(where + ": " + std::to_string(w) + " x " + std::to_string(h) + " does not match its size");
    } else if (type == "chlist") {
      // Channels: name, NUL, 16 bytes (type, pLinear, reserved, x and y sampling); an empty name ends the list.
      for (;;) {
        const std::string channel = readName(where + ": a channel name", at + len);
        if (channel.empty()) break;
        if (is.tellg() + 16 > at + len) fail(where + ": channel " + channel + " runs past the attribute's size");
        is.seekg(is.tellg() + 16);
      }
      if (is.tellg() != at + len)
        fail(where + ": the channel list ends " + std::to_string(at + len - is.tellg()) +
             " bytes before the attribute's size");
    } else if (type == "floatvector" && len % 4) {
      fail(where + ": size " + std::to_string(len) + " is not a multiple of 4");
    }
    is.seekg(at + len);
  }
  scan.headerEnd = is.tellg();
  return scan;
}

// The plausibility bound on what the planes of a file of `size` bytes may take (see ExrReadLimits):
// deflate, which ZIP compression is, cannot exceed 1032:1; constant maps reach about 1000:1.
constexpr uint64_t kAlwaysPlausibleBytes = uint64_t(64) << 20;
constexpr uint64_t kMaxCompressionRatio = 16384;

// Scan lines per chunk (OpenEXR's line buffers); unknown kinds count as 1, the strictest bound.
uint64_t linesPerChunk(Imf::Compression c) {
  switch (c) {
    case Imf::ZIP_COMPRESSION:
    case Imf::PXR24_COMPRESSION: return 16;
    case Imf::PIZ_COMPRESSION:
    case Imf::B44_COMPRESSION:
    case Imf::B44A_COMPRESSION:
    case Imf::DWAA_COMPRESSION: return 32;
    case Imf::DWAB_COMPRESSION: return 256;
    default: return 1;
  }
}

// Reads a whole EXR from a stream of `size` bytes (see readExr). Everything OpenEXR throws (Iex
// exceptions, std::bad_alloc) becomes an InputError naming the file.
ExrImage readExrStream(Imf::IStream& is, uint64_t size, const std::string& name, const ExrReadLimits& limits) {
  registerTypes();
  ExrImage img;
  try {
    const HeaderScan scan = prescanHeader(is, size, name);
    const uint64_t headerEnd = scan.headerEnd;
    int version = scan.version;  // Header::readFrom takes it by reference
    // Read the header alone first (now safe to), to check the sizes the pixels would need before
    // OpenEXR allocates its offset tables and line buffers and this reader its planes.
    is.seekg(8);
    Imf::Header header;
    header.readFrom(is, version);
    header.sanityCheck(Imf::isTiled(version));
    const Imath::Box2i dw = header.dataWindow();
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, h = int64_t(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || h <= 0 || uint64_t(w) * uint64_t(h) > limits.maxPixels)
      throw InputError(name + ": implausible data window " + std::to_string(w) + "x" + std::to_string(h));
    uint64_t channels = 0;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) ++channels;
    const uint64_t planeBytes = uint64_t(w) * uint64_t(h) * channels * sizeof(float);
    const uint64_t plausible = std::max(kAlwaysPlausibleBytes, size * kMaxCompressionRatio);
    if (planeBytes > plausible || (limits.maxPlaneBytes && planeBytes > limits.maxPlaneBytes))
      throw InputError(name + ": implausible data window " + std::to_string(w) + "x" + std::to_string(h) + " with " +
                       std::to_string(channels) + " channels for a file of " + std::to_string(size) + " bytes");
    uint64_t chunks;
    if (Imf::isTiled(version)) {
      const Imf::TileDescription& t = header.tileDescription();
      if (t.xSize < 1 || t.ySize < 1 || uint64_t(t.xSize) * t.ySize * channels * sizeof(float) > plausible)
        throw InputError(name + ": implausible tile size " + std::to_string(t.xSize) + "x" + std::to_string(t.ySize));
      chunks = ((uint64_t(w) + t.xSize - 1) / t.xSize) * ((uint64_t(h) + t.ySize - 1) / t.ySize);  // level 0 alone
    } else {
      chunks = (uint64_t(h) + linesPerChunk(header.compression()) - 1) / linesPerChunk(header.compression());
    }
    if (headerEnd + 8 * chunks > size)
      throw InputError(name + ": truncated EXR: the offset table of " + std::to_string(chunks) + " chunks needs " +
                       std::to_string(8 * chunks) + " bytes after the header, the file has " +
                       std::to_string(size - std::min(size, headerEnd)));

    is.seekg(0);
    Imf::InputFile in(is);
    const Imf::Header& hdr = in.header();
    img.width = int(w);
    img.height = int(h);
    Imf::FrameBuffer fb;
    for (auto it = hdr.channels().begin(); it != hdr.channels().end(); ++it) img.channels.push_back(it.name());
    img.planes.resize(img.channels.size());
    for (size_t c = 0; c < img.channels.size(); ++c) {
      img.planes[c].assign(size_t(w) * size_t(h), 0.0f);
      // Make() offsets the base by the data window's origin in integer arithmetic (the origin may be
      // negative), so no out-of-range pointer is formed here.
      fb.insert(img.channels[c], Imf::Slice::Make(Imf::FLOAT, img.planes[c].data(), dw, sizeof(float),
                                                  sizeof(float) * size_t(w)));
    }
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    for (auto it = hdr.begin(); it != hdr.end(); ++it) {
      const Imf::Attribute& a = it.attribute();
      std::string name = it.name();
      if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&a)) img.set(name, s->value());
      else if (auto* i = dynamic_cast<const Imf::IntAttribute*>(&a)) img.set(name, i->value());
      else if (auto* f = dynamic_cast<const Imf::FloatAttribute*>(&a)) img.set(name, f->value());
      else if (auto* d = dynamic_cast<const Imf::DoubleAttribute*>(&a)) img.set(name, d->value());
      else if (auto* v3i = dynamic_cast<const Imf::V3iAttribute*>(&a))
        img.set(name, glm::ivec3(v3i->value().x, v3i->value().y, v3i->value().z));
      else if (auto* v3f = dynamic_cast<const Imf::V3fAttribute*>(&a))
        img.set(name, glm::vec3(v3f->value().x, v3f->value().y, v3f->value().z));
      else if (auto* m = dynamic_cast<const Imf::M44fAttribute*>(&a)) {
        glm::mat4 g;
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c) g[r][c] = m->value()[r][c];
        img.set(name, g);
      } else if (auto* b = dynamic_cast<const Imf::Box3fAttribute*>(&a)) {
        Box3 box;
        box.lo = glm::vec3(b->value().min.x, b->value().min.y, b->value().min.z);
        box.hi = glm::vec3(b->value().max.x, b->value().max.y, b->value().max.z);
        img.set(name, box);
      } else if (auto* fv = dynamic_cast<const Imf::FloatVectorAttribute*>(&a))
        img.set(name, fv->value());
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(name + ": cannot read EXR: " + e.what());
  }
  return img;
}

}  // namespace

ExrImage readExr(const fs::path& file, const ExrReadLimits& limits) {
  const std::string name = pathString(file);
  std::error_code ec;
  const uint64_t size = fs::file_size(file, ec);
  if (ec) throw InputError(name + ": cannot read EXR: " + ec.message());
  try {
    Imf::StdIFStream is(file.c_str());
    return readExrStream(is, size, name, limits);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(name + ": cannot read EXR: " + e.what());
  }
}

ExrImage readExrFromMemory(const std::vector<uint8_t>& bytes, const std::string& name, const ExrReadLimits& limits) {
  MemoryIStream is(bytes, name);
  return readExrStream(is, bytes.size(), name, limits);
}

std::string formatExrValue(const ExrValue& value) {
  std::ostringstream s;
  s.precision(9);
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::string>) s << '"' << v << '"';
        else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, float> || std::is_same_v<T, double>) s << v;
        else if constexpr (std::is_same_v<T, glm::ivec3> || std::is_same_v<T, glm::vec3>)
          s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
        else if constexpr (std::is_same_v<T, glm::mat4>) {
          s << "[";
          for (int c = 0; c < 4; ++c) {
            s << (c ? ", " : "") << "(";
            for (int r = 0; r < 4; ++r) s << (r ? ", " : "") << v[c][r];
            s << ")";
          }
          s << "] (columns)";
        } else if constexpr (std::is_same_v<T, Box3>)
          s << "(" << v.lo.x << ", " << v.lo.y << ", " << v.lo.z << ") - (" << v.hi.x << ", " << v.hi.y << ", "
            << v.hi.z << ")";
        else if constexpr (std::is_same_v<T, std::vector<float>>) {
          s << "[";
          for (size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
          s << "]";
        }
      },
      value);
  return s.str();
}

}  // namespace aobake
