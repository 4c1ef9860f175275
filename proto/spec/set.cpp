// Setting fields by path through protobuf reflection: "a.b[2].c=value". No hand-written field list.
#include <google/protobuf/descriptor.h>

#include <cerrno>
#include <cstdlib>
#include <limits>

#include "soilsweep/spec/spec.hpp"

namespace soilsweep::spec {
namespace pb = google::protobuf;

namespace {

struct Segment {
  std::string name;
  int index = -1;  // -1: no [i]
};

std::vector<Segment> split_path(const std::string& path, const std::string& where) {
  std::vector<Segment> out;
  size_t start = 0;
  while (start <= path.size()) {
    size_t dot = path.find('.', start);
    std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    Segment seg;
    if (auto lb = part.find('['); lb != std::string::npos) {
      auto rb = part.find(']', lb);
      if (rb == std::string::npos || rb != part.size() - 1)
        throw SpecError(where + ": field path '" + path + "': expected name[index]");
      char* end = nullptr;
      long idx = std::strtol(part.c_str() + lb + 1, &end, 10);
      if (end != part.c_str() + rb || idx < 0)
        throw SpecError(where + ": field path '" + path + "': expected a non-negative index in []");
      seg.index = static_cast<int>(idx);
      part = part.substr(0, lb);
    }
    if (part.empty()) throw SpecError(where + ": field path '" + path + "': empty component");
    seg.name = part;
    out.push_back(seg);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return out;
}

std::string known_fields(const pb::Descriptor& d) {
  std::string s;
  for (int i = 0; i < d.field_count(); ++i) s += (i ? ", " : "") + d.field(i)->name();
  return s;
}

const pb::FieldDescriptor* find_field(const pb::Descriptor& d, const std::string& name, const std::string& path,
                                      const std::string& where) {
  const pb::FieldDescriptor* f = d.FindFieldByName(name);
  if (!f)
    throw SpecError(where + ": unknown field '" + path + "': '" + name + "' is not a field of " + d.name() +
                    " (fields: " + known_fields(d) + ")");
  return f;
}

double parse_double(const std::string& v, const std::string& path, const std::string& where) {
  errno = 0;
  char* end = nullptr;
  double x = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || errno == ERANGE)
    throw SpecError(where + ": field '" + path + "' = '" + v + "': expected a number");
  return x;
}

long long parse_int(const std::string& v, const std::string& path, const std::string& where, bool is_unsigned) {
  errno = 0;
  char* end = nullptr;
  long long x = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || end != v.c_str() + v.size() || errno == ERANGE || (is_unsigned && x < 0))
    throw SpecError(where + ": field '" + path + "' = '" + v + "': expected " +
                    (is_unsigned ? "a non-negative integer" : "an integer"));
  return x;
}

void set_scalar(pb::Message& m, const pb::FieldDescriptor* f, int index, const std::string& v,
                const std::string& path, const std::string& where) {
  const pb::Reflection* r = m.GetReflection();
  const bool rep = f->is_repeated();
  if (rep && index < 0) {
    // A repeated scalar without an index: the value is a comma-separated list that replaces it.
    r->ClearField(&m, f);
    size_t start = 0;
    while (start <= v.size()) {
      size_t comma = v.find(',', start);
      std::string item = v.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (!item.empty()) set_scalar(m, f, r->FieldSize(m, f), item, path, where);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    return;
  }
  if (rep && index > r->FieldSize(m, f))
    throw SpecError(where + ": field '" + path + "': index " + std::to_string(index) + " beyond the list size " +
                    std::to_string(r->FieldSize(m, f)));
  const bool append = rep && index == r->FieldSize(m, f);
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_DOUBLE: {
      double x = parse_double(v, path, where);
      if (!rep) r->SetDouble(&m, f, x);
      else if (append) r->AddDouble(&m, f, x);
      else r->SetRepeatedDouble(&m, f, index, x);
      break;
    }
    case pb::FieldDescriptor::CPPTYPE_FLOAT: {
      float x = static_cast<float>(parse_double(v, path, where));
      if (!rep) r->SetFloat(&m, f, x);
      else if (append) r->AddFloat(&m, f, x);
      else r->SetRepeatedFloat(&m, f, index, x);
      break;
    }
    case pb::FieldDescriptor::CPPTYPE_INT32: {
      long long x = parse_int(v, path, where, false);
      if (x < std::numeric_limits<int32_t>::min() || x > std::numeric_limits<int32_t>::max())
        throw SpecError(where + ": field '" + path + "' = '" + v + "': expected a 32-bit integer");
      if (!rep) r->SetInt32(&m, f, static_cast<int32_t>(x));
      else if (append) r->AddInt32(&m, f, static_cast<int32_t>(x));
      else r->SetRepeatedInt32(&m, f, index, static_cast<int32_t>(x));
      break;
    }
    case pb::FieldDescriptor::CPPTYPE_INT64: {
      long long x = parse_int(v, path, where, false);
      if (!rep) r->SetInt64(&m, f, x);
      else if (append) r->AddInt64(&m, f, x);
      else r->SetRepeatedInt64(&m, f, index, x);
      break;
    }
    case pb::FieldDescriptor::CPPTYPE_UINT32:
    case pb::FieldDescriptor::CPPTYPE_UINT64: {
      long long x = parse_int(v, path, where, true);
      if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_UINT32) {
        if (x > std::numeric_limits<uint32_t>::max())
          throw SpecError(where + ": field '" + path + "' = '" + v + "': expected a 32-bit unsigned integer");
        if (!rep) r->SetUInt32(&m, f, static_cast<uint32_t>(x));
        else if (append) r->AddUInt32(&m, f, static_cast<uint32_t>(x));
        else r->SetRepeatedUInt32(&m, f, index, static_cast<uint32_t>(x));
      } else {
        if (!rep) r->SetUInt64(&m, f, static_cast<uint64_t>(x));
        else if (append) r->AddUInt64(&m, f, static_cast<uint64_t>(x));
        else r->SetRepeatedUInt64(&m, f, index, static_cast<uint64_t>(x));
      }
      break;
    }
    case pb::FieldDescriptor::CPPTYPE_BOOL: {
      bool x;
      if (v == "true" || v == "1") x = true;
      else if (v == "false" || v == "0") x = false;
      else throw SpecError(where + ": field '" + path + "' = '" + v + "': expected true or false");
      if (!rep) r->SetBool(&m, f, x);
      else if (append) r->AddBool(&m, f, x);
      else r->SetRepeatedBool(&m, f, index, x);
      break;
    }
    case pb::FieldDescriptor::CPPTYPE_STRING:
      if (!rep) r->SetString(&m, f, v);
      else if (append) r->AddString(&m, f, v);
      else r->SetRepeatedString(&m, f, index, v);
      break;
    case pb::FieldDescriptor::CPPTYPE_ENUM: {
      const pb::EnumDescriptor* e = f->enum_type();
      const pb::EnumValueDescriptor* ev = e->FindValueByName(v);
      if (!ev) {
        std::string names;
        // every value a spec may name: an enum's 0 is left out where it only means "not set"
        // (X_UNSPECIFIED), not where it is a value of its own (Precision DOUBLE, WALL_LAW_AS_PARTICLES)
        for (int i = 0; i < e->value_count(); ++i) {
          const std::string& n = e->value(i)->name();
          const bool unset = e->value(i)->number() == 0 && n.ends_with("_UNSPECIFIED");
          if (!unset) names += (names.empty() ? "" : ", ") + n;
        }
        throw SpecError(where + ": field '" + path + "' = '" + v + "': expected one of " + names);
      }
      if (!rep) r->SetEnum(&m, f, ev);
      else if (append) r->AddEnum(&m, f, ev);
      else r->SetRepeatedEnum(&m, f, index, ev);
      break;
    }
    case pb::FieldDescriptor::CPPTYPE_MESSAGE:
      throw SpecError(where + ": field '" + path + "' is a message, expected a path to one of its fields (" +
                      known_fields(*f->message_type()) + ")");
  }
}

}  // namespace

void set_field(pb::Message& msg, const std::string& path, const std::string& value, const std::string& where) {
  auto segs = split_path(path, where);
  pb::Message* m = &msg;
  for (size_t i = 0; i < segs.size(); ++i) {
    const pb::FieldDescriptor* f = find_field(*m->GetDescriptor(), segs[i].name, path, where);
    const bool last = i + 1 == segs.size();
    if (segs[i].index >= 0 && !f->is_repeated())
      throw SpecError(where + ": field '" + path + "': '" + segs[i].name + "' is not a list, expected no [index]");
    if (last) {
      set_scalar(*m, f, segs[i].index, value, path, where);
      return;
    }
    if (f->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE)
      throw SpecError(where + ": unknown field '" + path + "': '" + segs[i].name + "' is a scalar and has no fields");
    const pb::Reflection* r = m->GetReflection();
    if (f->is_repeated()) {
      if (segs[i].index < 0)
        throw SpecError(where + ": field '" + path + "': '" + segs[i].name + "' is a list, expected " + segs[i].name + "[index]");
      const int size = r->FieldSize(*m, f);
      if (segs[i].index > size)
        throw SpecError(where + ": field '" + path + "': index " + std::to_string(segs[i].index) +
                        " beyond the list size " + std::to_string(size));
      m = segs[i].index == size ? r->AddMessage(m, f) : r->MutableRepeatedMessage(m, f, segs[i].index);
    } else {
      m = r->MutableMessage(m, f);
    }
  }
}

void check_field_path(const pb::Descriptor& desc, const std::string& path, const std::string& where) {
  auto segs = split_path(path, where);
  const pb::Descriptor* d = &desc;
  for (size_t i = 0; i < segs.size(); ++i) {
    const pb::FieldDescriptor* f = find_field(*d, segs[i].name, path, where);
    const bool last = i + 1 == segs.size();
    if (last) {
      if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE)
        throw SpecError(where + ": field '" + path + "' is a message, expected a path to one of its fields (" +
                        known_fields(*f->message_type()) + ")");
      return;
    }
    if (f->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE)
      throw SpecError(where + ": unknown field '" + path + "': '" + segs[i].name + "' is a scalar and has no fields");
    d = f->message_type();
  }
}

void apply_set(pb::Message& msg, const std::string& assignment, const std::string& where) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SpecError(where + ": '" + assignment + "': expected path=value, e.g. material.static_friction=0.4");
  set_field(msg, assignment.substr(0, eq), assignment.substr(eq + 1), where);
}

}  // namespace soilsweep::spec
