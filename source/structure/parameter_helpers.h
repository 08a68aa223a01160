// ifed-heart: helpers shared by the files of StructureParameters (not
// installed).
#ifndef ifed_structure_parameter_helpers_h
#define ifed_structure_parameter_helpers_h

#include <fstream>
#include <string>

namespace ifed
{
  namespace structure
  {
    namespace internal
    {
      /** @p file as given when empty, absolute or found from the working
       * directory, else relative to @p input_directory. */
      inline std::string
      resolve(const std::string &file, const std::string &input_directory)
      {
        if (file.empty() || file[0] == '/')
          return file;
        if (std::ifstream(file).good())
          return file;
        return input_directory + "/" + file;
      }
    } // namespace internal
  }   // namespace structure
} // namespace ifed

#endif
