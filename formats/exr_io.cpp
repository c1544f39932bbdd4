#include "formats/exr_io.h"

#include <cmath>
#include <cstring>
#include <sstream>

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
#include <ImfStringAttribute.h>
#include <ImfVecAttribute.h>
#include <ImfXdr.h>

#include "bake/errors.h"
#include "formats/file_util.h"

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

ExrImage readExr(const fs::path& file) {
  registerTypes();
  ExrImage img;
  try {
    Imf::InputFile in(file.c_str());
    const Imf::Header& h = in.header();
    Imath::Box2i dw = h.dataWindow();
    img.width = dw.max.x - dw.min.x + 1;
    img.height = dw.max.y - dw.min.y + 1;
    if (img.width <= 0 || img.height <= 0 || size_t(img.width) * size_t(img.height) > (size_t(1) << 30))
      throw InputError(pathString(file) + ": implausible data window " + std::to_string(img.width) + "x" +
                       std::to_string(img.height));
    Imf::FrameBuffer fb;
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it) img.channels.push_back(it.name());
    img.planes.resize(img.channels.size());
    for (size_t c = 0; c < img.channels.size(); ++c) {
      img.planes[c].assign(size_t(img.width) * img.height, 0.0f);
      char* base = (char*)img.planes[c].data() - (size_t(dw.min.x) + size_t(dw.min.y) * img.width) * sizeof(float);
      fb.insert(img.channels[c], Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * size_t(img.width)));
    }
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    for (auto it = h.begin(); it != h.end(); ++it) {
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
    throw InputError(pathString(file) + ": cannot read EXR: " + e.what());
  }
  return img;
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
