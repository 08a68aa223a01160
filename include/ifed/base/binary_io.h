// ifed-heart: the binary reading and writing of checkpoints.
#ifndef ifed_base_binary_io_h
#define ifed_base_binary_io_h

#include <ifed/base/exceptions.h>

#include <array>
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

namespace ifed
{
  namespace binary
  {
    /** Raw bytes of a trivially copyable value: exact, so a resumed run repeats the original bit for bit. */
    template <typename T>
    void
    write(std::ostream &out, const T &value)
    {
      static_assert(std::is_trivially_copyable<T>::value, "raw bytes only");
      out.write(reinterpret_cast<const char *>(&value), sizeof(T));
    }

    template <typename T>
    void
    read(std::istream &in, T &value)
    {
      static_assert(std::is_trivially_copyable<T>::value, "raw bytes only");
      in.read(reinterpret_cast<char *>(&value), sizeof(T));
      require(bool(in), "the checkpoint ends early (a truncated or corrupt file)");
    }

    template <typename T>
    void
    write(std::ostream &out, const std::vector<T> &v)
    {
      write(out, std::uint64_t(v.size()));
      out.write(reinterpret_cast<const char *>(v.data()), std::streamsize(v.size() * sizeof(T)));
    }

    /** Read a vector written by write(); its length must be @p expected unless that is -1. */
    template <typename T>
    void
    read(std::istream &in, std::vector<T> &v, const long long expected = -1)
    {
      std::uint64_t n = 0;
      read(in, n);
      require(expected < 0 || n == std::uint64_t(expected),
              "the checkpoint holds an array of " + std::to_string(n) + " entries where this scene has " +
                std::to_string(expected) + " (a checkpoint of another scene or rank count)");
      require(n < (std::uint64_t(1) << 40), "the checkpoint is corrupt (an array of " + std::to_string(n) + " entries)");
      v.resize(n);
      in.read(reinterpret_cast<char *>(v.data()), std::streamsize(n * sizeof(T)));
      require(bool(in), "the checkpoint ends early (a truncated or corrupt file)");
    }

    inline void
    write(std::ostream &out, const std::string &s)
    {
      write(out, std::vector<char>(s.begin(), s.end()));
    }

    inline void
    read(std::istream &in, std::string &s)
    {
      std::vector<char> c;
      read(in, c);
      s.assign(c.begin(), c.end());
    }

    /** FNV-1a of bytes, to fingerprint a state or a text. */
    inline std::uint64_t
    fnv1a(const void *data, const std::size_t n, std::uint64_t h = 1469598103934665603ull)
    {
      const unsigned char *p = static_cast<const unsigned char *>(data);
      for (std::size_t i = 0; i < n; ++i)
        h = (h ^ p[i]) * 1099511628211ull;
      return h;
    }
  } // namespace binary
} // namespace ifed

#endif
