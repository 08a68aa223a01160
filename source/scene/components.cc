// ifed-heart: the registry of scene components and the rules of combining
// them.
#include <ifed/base/exceptions.h>
#include <ifed/scene/component.h>

#include <algorithm>

#include "component_kinds.h"

namespace ifed
{
  const std::vector<ComponentKind> &
  component_kinds()
  {
    static const std::vector<ComponentKind> kinds{structure_component_kind(),
                                                  fluid_component_kind(),
                                                  coupling_component_kind()};
    return kinds;
  }

  void
  check_component_combination(const std::vector<std::string> &names)
  {
    const auto has = [&](const std::string &n) {
      return std::find(names.begin(), names.end(), n) != names.end();
    };
    require(!names.empty(), "Components: the scene names no component");
    for (const auto &kind : component_kinds())
      {
        if (!has(kind.name))
          continue;
        bool        complete = true;
        std::string all;
        for (const auto &k : component_kinds())
          {
            const bool needed =
              std::find(kind.needs.begin(), kind.needs.end(), k.name) !=
              kind.needs.end();
            complete = complete && (!needed || has(k.name));
            if (needed || has(k.name))
              all += (all.empty() ? "" : ", ") + k.name;
          }
        require(complete,
                "Components: " + kind.name + " " + kind.needs_reason +
                  ": set Components = " + all);
      }
    // The quasi-static structure and the fluid have nothing to exchange
    // without the coupling: running both would be two unrelated solves.
    require(has("coupling") || !(has("structure") && has("fluid")),
            "Components = structure, fluid: the structure and the fluid run "
            "together only through the "
            "immersed coupling: set Components = structure, fluid, coupling");
  }

  std::vector<std::string>
  components_to_build(const std::vector<std::string> &names)
  {
    std::vector<std::string> built = names;
    for (const auto &kind : component_kinds())
      if (kind.builds_needs &&
          std::find(names.begin(), names.end(), kind.name) != names.end())
        for (const auto &need : kind.needs)
          built.erase(std::remove(built.begin(), built.end(), need),
                      built.end());
    return built;
  }
} // namespace ifed
