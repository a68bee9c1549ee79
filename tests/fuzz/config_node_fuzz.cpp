// ConfigNode's strict loader on arbitrary text, then a walk over every node
// with each typed accessor, and finish().
#include "fuzz_support.hpp"
#include "locoman/config/config_node.hpp"

namespace {

void walk(const locoman::ConfigNode& n, int depth) {
  if (depth > 80) locoman::fuzz::finding("ConfigNode deeper than its own cap");
  if (n.isMap()) {
    for (const std::string& k : n.keys()) {
      if (n.has(k)) {
        try {
          walk(n.child(k), depth + 1);
        } catch (const locoman::Error&) {
          // A scalar: try the scalar accessors; each may reject it.
          try { n.getDouble(k, -1e300, 1e300); } catch (const locoman::Error&) {}
          try { n.getInt(k, -1000000, 1000000); } catch (const locoman::Error&) {}
          try { n.getBool(k); } catch (const locoman::Error&) {}
          try { n.getString(k); } catch (const locoman::Error&) {}
          try { n.getVec3(k, -1e9, 1e9); } catch (const locoman::Error&) {}
        }
      }
    }
  } else if (n.isSequence()) {
    for (const locoman::ConfigNode& e : n.elements()) {
      try { e.asDouble(-1e300, 1e300); } catch (const locoman::Error&) {}
      if (e.isMap() || e.isSequence()) walk(e, depth + 1);
    }
  }
}

}  // namespace

LOCOMAN_FUZZ_TEXT(text) {
  const locoman::ConfigNode root = locoman::ConfigNode::loadString(text, "fuzz.yaml");
  walk(root, 0);
  root.finish();
}
