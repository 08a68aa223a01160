// ifed-heart: the registered kinds of scene component, one per file in
// source/scene/components/.
#ifndef ifed_scene_component_kinds_h
#define ifed_scene_component_kinds_h

#include <ifed/scene/component.h>

namespace ifed
{
  /** The quasi-static structure (quasi_static_structure.cc). */
  ComponentKind
  structure_component_kind();
  /** The fluid alone (fluid.cc). */
  ComponentKind
  fluid_component_kind();
  /** The parts immersed in the fluid (immersed_coupling.cc). */
  ComponentKind
  coupling_component_kind();
} // namespace ifed

#endif
