// The map (Fig. 9): its objects by name and by key.
#include "avsa/attention/map.hpp"

#include <algorithm>

namespace avsa::attention {

const MapObject* AttentionMap::find(const std::string& name) const {
  const auto it = std::find_if(objects.begin(), objects.end(),
                               [&](const MapObject& o) { return o.name == name; });
  return it == objects.end() ? nullptr : &*it;
}

const MapObject* AttentionMap::byKey(int key) const {
  const auto it = std::find_if(objects.begin(), objects.end(),
                               [&](const MapObject& o) { return o.key == key; });
  return it == objects.end() ? nullptr : &*it;
}

}  // namespace avsa::attention
