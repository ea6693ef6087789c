// The plugin ABI: a plugin is a shared library that exports one C function,
// `tipcast_plugin_descriptor`, returning a versioned descriptor of its node kinds.
//
//   static const tipcast::KindDescriptor kKinds[] = {
//       tipcast::kind<Gain>("basic.gain", "multiplies a scalar by a gain"),
//   };
//   TIPCAST_PLUGIN("basic", "1.0.0", kKinds)
//
// The loader accepts a plugin whose ABI major equals the runtime's and whose minor is
// not newer. Bump the minor for additions that old plugins do not need to know about,
// the major for anything that changes the layout of these structs or of Node.
#pragma once

#include <cstddef>
#include <cstdint>

#include "tipcast/sdk/node.hpp"

// Major 2: EvalMetrics gained its `unit` (a std::string, returned by value from
// Node::metrics()), and Context warn(), warn_again(), device_opened(), NodeSpec::device().
// Major 3: plugin SDK headers in tipcast/sdk/ (docs/plugin-sdk.md); parameters come from
// described structs (NodeSpec::params; Param<T> and NodeSpec::param are gone); Image holds
// a shared cv::Mat; ConfigureContext is an interface; Node::metrics() returns Metrics.
#define TIPCAST_ABI_MAJOR 3
#define TIPCAST_ABI_MINOR 0

#if defined(__GNUC__)
#define TIPCAST_EXPORT __attribute__((visibility("default")))
#else
#define TIPCAST_EXPORT
#endif

namespace tipcast {

/// Kind flags.
enum KindFlags : std::uint32_t {
  kKindNone = 0,
  /// The node's output is its input delayed; a cycle through it is allowed.
  kKindBreaksCycles = 1u << 0,
};

struct KindDescriptor {
  const char* kind;         ///< "family.name"
  const char* description;  ///< one line
  Node* (*create)();        ///< new node; the runtime owns and deletes it
  std::uint32_t flags;
};

struct PluginDescriptor {
  std::uint32_t abi_major;
  std::uint32_t abi_minor;
  const char* name;
  const char* version;
  const KindDescriptor* kinds;
  std::size_t kind_count;
};

template <class N>
Node* create_node() {
  return new N();
}

template <class N>
constexpr KindDescriptor kind(const char* name, const char* description, std::uint32_t flags = kKindNone) {
  return KindDescriptor{name, description, &create_node<N>, flags};
}

}  // namespace tipcast

/// The exported symbol's name, for the loader.
#define TIPCAST_PLUGIN_SYMBOL "tipcast_plugin_descriptor"

#define TIPCAST_PLUGIN(NAME, VERSION, KINDS)                                                       \
  extern "C" TIPCAST_EXPORT const ::tipcast::PluginDescriptor* tipcast_plugin_descriptor() {       \
    static const ::tipcast::PluginDescriptor descriptor{TIPCAST_ABI_MAJOR, TIPCAST_ABI_MINOR, NAME, \
                                                        VERSION, KINDS,                             \
                                                        sizeof(KINDS) / sizeof((KINDS)[0])};        \
    return &descriptor;                                                                            \
  }
