#include "exporters/vrml/sound.h"

#include <set>

namespace iface {

bool addVrmlSoundtrack(Scene& scene, const std::string& url, const std::string& description, DiagnosticSink& sink) {
  Node* clock = nullptr;
  std::set<std::string> names;
  forEachNode(scene.root, true, [&](Node* n) {
    if (!n->def_name.empty()) names.insert(n->def_name);
    if (!clock && n->type && n->type->builtin && n->type->name == "TimeSensor") clock = n;
  });
  if (!clock) {
    sink.error({}, "bake: no TimeSensor to start the sound with");
    return false;
  }
  auto unique = [&](const std::string& base) {
    std::string name = base;
    for (int i = 2; names.count(name); ++i) name = base + "_" + std::to_string(i);
    names.insert(name);
    return name;
  };
  if (clock->def_name.empty()) clock->def_name = unique("IFACE_Clock");
  Node* clip = scene.newNode(builtinNodeType("AudioClip"));
  clip->def_name = unique("IFACE_Sound");
  clip->set("url", FieldValue::ofStrings(FieldType::MFString, {url}));
  clip->set("description", FieldValue::ofStrings(FieldType::SFString, {description}));
  Node* sound = scene.newNode(builtinNodeType("Sound"));
  sound->set("source", FieldValue::ofNodes(FieldType::SFNode, {clip}));
  // Heard alike everywhere (clause 6.42: full intensity inside the min ellipsoid): a voice over,
  // not a point source the viewer walks away from. Units: metres.
  sound->set("spatialize", FieldValue::ofBool(false));
  sound->set("minFront", FieldValue::ofFloats(FieldType::SFFloat, {1000}));
  sound->set("minBack", FieldValue::ofFloats(FieldType::SFFloat, {1000}));
  sound->set("maxFront", FieldValue::ofFloats(FieldType::SFFloat, {1000}));
  sound->set("maxBack", FieldValue::ofFloats(FieldType::SFFloat, {1000}));
  scene.root.statements.push_back({Statement::Kind::kNode, sound, nullptr, nullptr});
  Route* r = scene.newRoute();
  r->from_node = clock->def_name;
  r->from_event = "cycleTime";
  r->to_node = clip->def_name;
  r->to_event = "set_startTime";
  r->from = clock;
  r->to = clip;
  scene.root.statements.push_back({Statement::Kind::kRoute, nullptr, nullptr, r});
  return true;
}

}  // namespace iface
