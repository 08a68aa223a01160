// ifed-heart: the binary reading and writing of checkpoints.
#ifndef ifed_base_binary_io_h
#define ifed_base_binary_io_h

#include <ifed/base/exceptions.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <istream>
#include <ostream>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <mpi.h>

namespace ifed
{
  namespace binary
  {
    /** Raw bytes of a trivially copyable value: exact, so a resumed run repeats
     * the original bit for bit. */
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
      require(bool(in),
              "the checkpoint ends early (a truncated or corrupt file)");
    }

    template <typename T>
    void
    write(std::ostream &out, const std::vector<T> &v)
    {
      write(out, std::uint64_t(v.size()));
      out.write(reinterpret_cast<const char *>(v.data()),
                std::streamsize(v.size() * sizeof(T)));
    }

    /** Read a vector written by write(); its length must be @p expected unless
     * that is -1. */
    template <typename T>
    void
    read(std::istream &in, std::vector<T> &v, const long long expected = -1)
    {
      std::uint64_t n = 0;
      read(in, n);
      require(expected < 0 || n == std::uint64_t(expected),
              "the checkpoint holds an array of " + std::to_string(n) +
                " entries where this scene has " + std::to_string(expected) +
                " (a checkpoint of another scene or rank count)");
      require(n < (std::uint64_t(1) << 40),
              "the checkpoint is corrupt (an array of " + std::to_string(n) +
                " entries)");
      v.resize(n);
      in.read(reinterpret_cast<char *>(v.data()),
              std::streamsize(n * sizeof(T)));
      require(bool(in),
              "the checkpoint ends early (a truncated or corrupt file)");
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

    /** The owned entries of a distributed (Trilinos) vector, in raw bytes. */
    template <typename Vector>
    void
    write_owned(std::ostream &out, const Vector &v)
    {
      const double *a = v.trilinos_vector()[0];
      write(out, std::vector<double>(a, a + v.locally_owned_size()));
    }

    template <typename Vector>
    void
    read_owned(std::istream &in, Vector &v)
    {
      std::vector<double> a;
      read(in, a, (long long)v.locally_owned_size());
      std::copy(a.begin(), a.end(), v.trilinos_vector()[0]);
    }

    /** A series' rows and its output records (time, file) as a component saves
     * them. */
    inline void
    write_rows_and_records(
      std::ostream                                      &out,
      const std::vector<std::vector<double>>            &rows,
      const std::vector<std::pair<double, std::string>> &records)
    {
      write(out, std::uint64_t(rows.size()));
      for (const auto &r : rows)
        write(out, r);
      write(out, std::uint64_t(records.size()));
      for (const auto &e : records)
        {
          write(out, e.first);
          write(out, e.second);
        }
    }

    inline void
    read_rows_and_records(std::istream                                &in,
                          std::vector<std::vector<double>>            &rows,
                          std::vector<std::pair<double, std::string>> &records)
    {
      std::uint64_t n = 0;
      read(in, n);
      require(n < (std::uint64_t(1) << 40),
              "the checkpoint is corrupt (" + std::to_string(n) +
                " series rows)");
      rows.resize(n);
      for (auto &r : rows)
        read(in, r);
      read(in, n);
      require(n < (std::uint64_t(1) << 40),
              "the checkpoint is corrupt (" + std::to_string(n) +
                " output records)");
      records.resize(n);
      for (auto &e : records)
        {
          read(in, e.first);
          read(in, e.second);
        }
    }

    /** FNV-1a of bytes, to fingerprint a state or a text. */
    inline std::uint64_t
    fnv1a(const void       *data,
          const std::size_t n,
          std::uint64_t     h = 1469598103934665603ull)
    {
      const unsigned char *p = static_cast<const unsigned char *>(data);
      for (std::size_t i = 0; i < n; ++i)
        h = (h ^ p[i]) * 1099511628211ull;
      return h;
    }

    /** The hash of every rank's @p local hash in rank order, in hex, on all
     * ranks. Collective. */
    inline std::string
    checksum_over_ranks(const std::uint64_t local, const MPI_Comm comm)
    {
      int rank = 0, n_ranks = 1;
      MPI_Comm_rank(comm, &rank);
      MPI_Comm_size(comm, &n_ranks);
      std::vector<std::uint64_t> all(rank == 0 ? n_ranks : 0);
      MPI_Gather(&local, 1, MPI_UINT64_T, all.data(), 1, MPI_UINT64_T, 0, comm);
      std::uint64_t total =
        fnv1a(all.data(), all.size() * sizeof(std::uint64_t));
      MPI_Bcast(&total, 1, MPI_UINT64_T, 0, comm);
      std::ostringstream s;
      s << std::hex << total;
      return s.str();
    }
  } // namespace binary
} // namespace ifed

#endif
