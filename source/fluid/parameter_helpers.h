// ifed-heart: helpers shared by the files of FluidParameters (not installed).
#ifndef ifed_fluid_parameter_helpers_h
#define ifed_fluid_parameter_helpers_h

#include <deal.II/base/utilities.h>

#include <ifed/base/strings.h>

#include <string>
#include <vector>

namespace ifed
{
  namespace fluid
  {
    namespace internal
    {
      inline std::vector<double>
      numbers(const std::string &text, const std::string &name)
      {
        std::vector<double> v;
        for (const auto &piece :
             dealii::Utilities::split_string_list(text, ','))
          {
            if (trim(piece).empty())
              continue;
            v.push_back(to_double(trim(piece), name + " (in <" + text + ">)"));
          }
        return v;
      }
    } // namespace internal
  }   // namespace fluid
} // namespace ifed

#endif
