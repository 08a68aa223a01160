// ifed-heart: the material presets, private to Material (not installed).
#ifndef ifed_structure_material_presets_h
#define ifed_structure_material_presets_h

#include <ifed/structure/material.h>

#include <map>
#include <string>

namespace ifed
{
  namespace structure
  {
    namespace internal
    {
      struct Preset
      {
        Law    law;
        double a, b, a_f, b_f, kappa_f, theta_f, a_s, b_s, kappa_s, a_fs, b_fs,
          b_t;
        bool        tension_only;
        double      gamma_prestrain;
        const char *activation;
        const char *doc;
      };

      // The paper's parameter table (stiffnesses in kPa) plus the Land et al.
      // 2015 benchmark materials.
      const std::map<std::string, Preset> &
      presets();
    } // namespace internal
  }   // namespace structure
} // namespace ifed

#endif
