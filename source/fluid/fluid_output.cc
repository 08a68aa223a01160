#include <deal.II/base/hdf5.h>
#include <deal.II/base/point.h>

#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/fluid/navier_stokes.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "navier_stokes_internal.h"

namespace ifed
{
  namespace fluid
  {
    using namespace internal;

    template <int dim>
    void
    NavierStokes<dim>::cell_fields(std::vector<double> &u,
                                   std::vector<double> &p,
                                   std::vector<double> &w,
                                   std::vector<double> &divergence) const
    {
      // owned cells in C order (z slowest, x fastest); x has its ghosts filled
      const Index3 b = grid.begin, e = grid.end;
      u.clear();
      p.clear();
      w.clear();
      divergence.clear();
      auto uc = [&](int c, int i, int j, int k) {
        const std::size_t id = grid.index(i, j, k);
        return 0.5 * (x.u[c][id] + x.u[c][id + grid.stride[c]]);
      };
      const double inv2h = 0.5 / h;
      for (int k = b[2]; k < e[2]; ++k)
        for (int j = b[1]; j < e[1]; ++j)
          for (int i = b[0]; i < e[0]; ++i)
            {
              const std::size_t id = grid.index(i, j, k);
              for (unsigned int c = 0; c < 3; ++c)
                u.push_back(c < dim ? uc(c, i, j, k) : 0.0);
              p.push_back(x.p[id]);
              // vorticity by central differences of the cell-centred velocity
              auto dd = [&](int c, int d) {
                int ip[3] = {i, j, k}, im[3] = {i, j, k};
                ip[d] += 1;
                im[d] -= 1;
                return (uc(c, ip[0], ip[1], ip[2]) -
                        uc(c, im[0], im[1], im[2])) *
                       inv2h;
              };
              if (dim == 2)
                {
                  w.push_back(0.0);
                  w.push_back(0.0);
                  w.push_back(dd(1, 0) - dd(0, 1));
                }
              else
                {
                  w.push_back(dd(2, 1) - dd(1, 2));
                  w.push_back(dd(0, 2) - dd(2, 0));
                  w.push_back(dd(1, 0) - dd(0, 1));
                }
              double div = 0;
              for (unsigned int c = 0; c < dim; ++c)
                div += x.u[c][id + grid.stride[c]] - x.u[c][id];
              divergence.push_back(div / h - source[id] - scene_source[id]);
            }
    }

    template <int dim>
    void
    NavierStokes<dim>::write_hdf5(const unsigned int number) const
    {
      std::ostringstream base;
      base << "fluid-" << std::setw(5) << std::setfill('0') << number << ".h5";
      std::vector<double> uc, pc, wc, dc;
      cell_fields(uc, pc, wc, dc);
      dealii::HDF5::File   file(prm.output_directory + "/" + base.str(),
                              dealii::HDF5::File::FileAccessMode::create,
                              comm);
      std::vector<hsize_t> dims, offset, count;
      for (int d = dim - 1; d >= 0; --d)
        {
          dims.push_back(grid.n[d]);
          offset.push_back(grid.begin[d]);
          count.push_back(grid.end[d] - grid.begin[d]);
        }
      auto write = [&](const char                *name,
                       const std::vector<double> &v,
                       const unsigned int         components) {
        std::vector<hsize_t> d = dims, o = offset, c = count;
        if (components > 1)
          {
            d.push_back(components);
            o.push_back(0);
            c.push_back(components);
          }
        auto set = file.create_dataset<double>(name, d);
        set.write_hyperslab(v, o, c);
      };
      write("u", uc, 3);
      write("p", pc, 1);
      write("vorticity", wc, 3);
      write("divergence", dc, 1);
    }

    template <int dim>
    void
    NavierStokes<dim>::write_vtu(const unsigned int number) const
    {
      const int rank = grid.rank;
      int       n_ranks;
      MPI_Comm_size(comm, &n_ranks);
      std::ostringstream base;
      base << "fluid-" << std::setw(5) << std::setfill('0') << number;
      Index3 b = grid.begin, e = grid.end;
      Index3 np{{1, 1, 1}};
      for (unsigned int d = 0; d < 3; ++d)
        np[d] = (d < dim) ? e[d] - b[d] + 1 : 1;
      const std::size_t n_points = std::size_t(np[0]) * np[1] * np[2];
      std::size_t       n_cells  = 1;
      for (unsigned int d = 0; d < dim; ++d)
        n_cells *= e[d] - b[d];
      std::ostringstream out;
      out << std::setprecision(9);
      out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" "
             "version=\"0.1\">\n<UnstructuredGrid>\n"
          << "<Piece NumberOfPoints=\"" << n_points << "\" NumberOfCells=\""
          << n_cells << "\">\n"
          << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" "
             "format=\"ascii\">\n";
      for (int k = 0; k < np[2]; ++k)
        for (int j = 0; j < np[1]; ++j)
          for (int i = 0; i < np[0]; ++i)
            out << prm.lower[0] + (b[0] + i) * h << ' '
                << prm.lower[1] + (b[1] + j) * h << ' '
                << (dim == 3 ? prm.lower[2] + (b[2] + k) * h : 0.0) << '\n';
      out << "</DataArray></Points>\n<Cells><DataArray type=\"Int64\" "
             "Name=\"connectivity\" format=\"ascii\">\n";
      auto pid = [&](int i, int j, int k) {
        return std::size_t(i) + std::size_t(j) * np[0] +
               std::size_t(k) * np[0] * np[1];
      };
      for (int k = 0; k < (dim == 3 ? e[2] - b[2] : 1); ++k)
        for (int j = 0; j < e[1] - b[1]; ++j)
          for (int i = 0; i < e[0] - b[0]; ++i)
            {
              out << pid(i, j, k) << ' ' << pid(i + 1, j, k) << ' '
                  << pid(i + 1, j + 1, k) << ' ' << pid(i, j + 1, k);
              if (dim == 3)
                out << ' ' << pid(i, j, k + 1) << ' ' << pid(i + 1, j, k + 1)
                    << ' ' << pid(i + 1, j + 1, k + 1) << ' '
                    << pid(i, j + 1, k + 1);
              out << '\n';
            }
      out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" "
             "format=\"ascii\">\n";
      for (std::size_t c = 1; c <= n_cells; ++c)
        out << c * (dim == 3 ? 8 : 4) << '\n';
      out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" "
             "format=\"ascii\">\n";
      for (std::size_t c = 0; c < n_cells; ++c)
        out << (dim == 3 ? 12 : 9) << '\n';
      out << "</DataArray></Cells>\n<CellData Scalars=\"p\" Vectors=\"u\">\n";
      std::vector<double> uc, pc, wc, dc;
      cell_fields(uc, pc, wc, dc);
      auto array = [&](const char                *name,
                       const std::vector<double> &v,
                       const unsigned int         components) {
        out << "<DataArray type=\"Float64\" Name=\"" << name << "\""
            << (components > 1 ? " NumberOfComponents=\"3\"" : "")
            << " format=\"ascii\">\n";
        for (std::size_t m = 0; m < v.size(); ++m)
          out << v[m] << ((m + 1) % components == 0 ? '\n' : ' ');
        out << "</DataArray>\n";
      };
      array("u", uc, 3);
      array("p", pc, 1);
      array("vorticity", wc, 3);
      array("divergence", dc, 1);
      out << "</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
      write_file_atomically(prm.output_directory + "/" + base.str() + "." +
                              std::to_string(rank) + ".vtu",
                            out.str());
      if (rank == 0)
        {
          std::ostringstream p;
          p << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" "
               "version=\"0.1\">\n"
            << "<PUnstructuredGrid GhostLevel=\"0\">\n<PPoints><PDataArray "
               "type=\"Float64\" NumberOfComponents=\"3\"/></PPoints>\n"
            << "<PCellData Scalars=\"p\" Vectors=\"u\">\n<PDataArray "
               "type=\"Float64\" Name=\"u\" NumberOfComponents=\"3\"/>\n"
            << "<PDataArray type=\"Float64\" Name=\"p\"/>\n<PDataArray "
               "type=\"Float64\" Name=\"vorticity\" "
               "NumberOfComponents=\"3\"/>\n"
            << "<PDataArray type=\"Float64\" "
               "Name=\"divergence\"/>\n</PCellData>\n";
          for (int r = 0; r < n_ranks; ++r)
            p << "<Piece Source=\"" << base.str() << "." << r << ".vtu\"/>\n";
          p << "</PUnstructuredGrid>\n</VTKFile>\n";
          write_file_atomically(prm.output_directory + "/" + base.str() +
                                  ".pvtu",
                                p.str());
        }
    }

    template <int dim>
    void
    NavierStokes<dim>::write_profiles()
    {
      // u along the vertical centre line, v along the horizontal one (cavity)
      const int nx = grid.n[0], ny = grid.n[1];
      require(nx % 2 == 0 && ny % 2 == 0,
              "Fluid/Output/Centreline profiles needs even cell counts");
      std::vector<double> u_line(ny, 0.0), v_line(nx, 0.0);
      const int           kz = dim == 3 ? grid.n[2] / 2 : 0;
      const bool k_mine = dim == 2 || (kz >= grid.begin[2] && kz < grid.end[2]);
      if (k_mine && nx / 2 >= grid.begin[0] && nx / 2 < grid.end[0])
        for (int j = grid.begin[1]; j < grid.end[1]; ++j)
          u_line[j] = x.u[0][grid.index(nx / 2, j, kz)];
      if (k_mine && ny / 2 >= grid.begin[1] && ny / 2 < grid.end[1])
        for (int i = grid.begin[0]; i < grid.end[0]; ++i)
          v_line[i] = x.u[1][grid.index(i, ny / 2, kz)];
      MPI_Allreduce(MPI_IN_PLACE, u_line.data(), ny, MPI_DOUBLE, MPI_SUM, comm);
      MPI_Allreduce(MPI_IN_PLACE, v_line.data(), nx, MPI_DOUBLE, MPI_SUM, comm);
      collective_output(comm, grid.rank == 0, prm.output_directory, [&]() {
        std::ostringstream out;
        out << std::setprecision(12) << "line,coordinate,value\n";
        for (int j = 0; j < ny; ++j)
          out << "u_vertical," << prm.lower[1] + (j + 0.5) * h << ","
              << u_line[j] << "\n";
        for (int i = 0; i < nx; ++i)
          out << "v_horizontal," << prm.lower[0] + (i + 0.5) * h << ","
              << v_line[i] << "\n";
        write_file_atomically(prm.output_directory + "/centrelines.csv",
                              out.str());
      });
      if (prm.reference_profiles.empty())
        return;
      // compare with the reference at its points: linear interpolation
      // between cell centres and the wall values at the ends
      auto wall_value = [&](const unsigned int side,
                            const unsigned int c,
                            const double       coordinate) {
        if (!wall_functions[side])
          return 0.0;
        dealii::Point<dim> pt;
        for (unsigned int d = 0; d < dim; ++d)
          pt[d] = 0.5 * (prm.lower[d] + prm.upper[d]);
        pt[side / 2] = (side % 2) ? prm.upper[side / 2] : prm.lower[side / 2];
        (void)coordinate;
        wall_functions[side]->set_time(t);
        return wall_functions[side]->value(pt, c);
      };
      auto interpolate = [&](const std::vector<double> &line,
                             const unsigned int         d,
                             const unsigned int         c,
                             const double               coordinate) {
        std::vector<double> xs{prm.lower[d]},
          vs{wall_value(2 * d, c, coordinate)};
        for (unsigned int m = 0; m < line.size(); ++m)
          {
            xs.push_back(prm.lower[d] + (m + 0.5) * h);
            vs.push_back(line[m]);
          }
        xs.push_back(prm.upper[d]);
        vs.push_back(wall_value(2 * d + 1, c, coordinate));
        const auto it = std::upper_bound(xs.begin(), xs.end(), coordinate);
        const std::size_t m =
          std::min<std::size_t>(std::max<std::ptrdiff_t>(it - xs.begin(), 1),
                                xs.size() - 1);
        const double w = (coordinate - xs[m - 1]) / (xs[m] - xs[m - 1]);
        return (1 - w) * vs[m - 1] + w * vs[m];
      };
      std::ifstream in(prm.reference_profiles);
      std::string   text, header;
      int           column = -1;
      double        err_u = 0, err_v = 0;
      unsigned int  n_points = 0;
      while (std::getline(in, text))
        {
          if (trim(text).empty() || trim(text)[0] == '#')
            continue;
          const auto fields = dealii::Utilities::split_string_list(text, ',');
          if (column < 0)
            {
              for (unsigned int f = 0; f < fields.size(); ++f)
                if (trim(fields[f]) == prm.reference_column)
                  column = int(f);
              require(column >= 2,
                      "Fluid/Output/Reference column: no column <" +
                        prm.reference_column + "> in <" +
                        prm.reference_profiles + ">");
              continue;
            }
          require(int(fields.size()) > column,
                  "Fluid/Output/Reference profiles: short line <" + text + ">");
          const double coordinate = std::stod(fields[1]),
                       value      = std::stod(fields[column]);
          if (trim(fields[0]) == "u_vertical")
            err_u =
              std::max(err_u,
                       std::abs(interpolate(u_line, 1, 0, coordinate) - value));
          else if (trim(fields[0]) == "v_horizontal")
            err_v =
              std::max(err_v,
                       std::abs(interpolate(v_line, 0, 1, coordinate) - value));
          ++n_points;
        }
      require(n_points > 0,
              "Fluid/Output/Reference profiles: no data in <" +
                prm.reference_profiles + ">");
      profile_errors = {{err_u, err_v}};
      log << "Fluid: centreline profiles against " << prm.reference_profiles
          << " (" << prm.reference_column << "): max |u - ref| = " << err_u
          << ", max |v - ref| = " << err_v << "\n";
    }

    template <int dim>
    void
    NavierStokes<dim>::output(const bool force_vtu)
    {
      const bool root = writer;
      if (write_files && prm.write_vtu &&
          (force_vtu ||
           (prm.vtu_interval > 0 && n_steps % prm.vtu_interval == 0)))
        {
          if (prm.hdf5_output)
            write_hdf5(vtu_count);
          else
            collective_output(comm, true, prm.output_directory, [&]() {
              write_vtu(vtu_count);
            });
          collective_output(comm, root, prm.output_directory, [&]() {
            std::ostringstream name;
            name << "fluid-" << std::setw(5) << std::setfill('0') << vtu_count
                 << (prm.hdf5_output ? ".h5" : ".pvtu");
            pvd_entries.emplace_back(t, name.str());
            if (prm.hdf5_output)
              {
                // XDMF time series of the HDF5 files (C order: z y x)
                std::ostringstream cells, points, origin, spacing, xdmf;
                for (int d = dim - 1; d >= 0; --d)
                  {
                    cells << (d == dim - 1 ? "" : " ") << grid.n[d];
                    points << (d == dim - 1 ? "" : " ") << grid.n[d] + 1;
                    origin << (d == dim - 1 ? "" : " ") << std::setprecision(17)
                           << prm.lower[d];
                    spacing << (d == dim - 1 ? "" : " ")
                            << std::setprecision(17) << h;
                  }
                xdmf << "<?xml version=\"1.0\" ?>\n<Xdmf "
                        "Version=\"2.0\">\n<Domain>\n"
                     << "<Grid Name=\"fluid\" GridType=\"Collection\" "
                        "CollectionType=\"Temporal\">\n";
                for (const auto &entry : pvd_entries)
                  {
                    xdmf << "<Grid Name=\"step\" GridType=\"Uniform\">\n<Time "
                            "Value=\""
                         << std::setprecision(12) << entry.first
                         << "\"/>\n<Topology TopologyType=\"" << dim
                         << "DCoRectMesh\" Dimensions=\"" << points.str()
                         << "\"/>\n<Geometry GeometryType=\""
                         << (dim == 3 ? "ORIGIN_DXDYDZ" : "ORIGIN_DXDY")
                         << "\">\n<DataItem Dimensions=\"" << dim
                         << "\" Format=\"XML\">" << origin.str()
                         << "</DataItem>\n<DataItem Dimensions=\"" << dim
                         << "\" Format=\"XML\">" << spacing.str()
                         << "</DataItem>\n</Geometry>\n";
                    for (const char *field :
                         {"u", "p", "vorticity", "divergence"})
                      {
                        const bool vector = field[0] == 'u' || field[0] == 'v';
                        xdmf << "<Attribute Name=\"" << field
                             << "\" AttributeType=\""
                             << (vector ? "Vector" : "Scalar")
                             << "\" Center=\"Cell\">\n<DataItem Dimensions=\""
                             << cells.str() << (vector ? " 3" : "")
                             << "\" NumberType=\"Float\" Precision=\"8\" "
                                "Format=\"HDF\">"
                             << entry.second << ":/" << field
                             << "</DataItem>\n</Attribute>\n";
                      }
                    xdmf << "</Grid>\n";
                  }
                xdmf << "</Grid>\n</Domain>\n</Xdmf>\n";
                write_file_atomically(prm.output_directory + "/fluid.xdmf",
                                      xdmf.str());
              }
            std::ostringstream pvd;
            pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" "
                   "version=\"0.1\">\n<Collection>\n";
            for (const auto &entry : pvd_entries)
              pvd << "<DataSet timestep=\"" << std::setprecision(12)
                  << entry.first << "\" file=\"" << entry.second << "\"/>\n";
            pvd << "</Collection>\n</VTKFile>\n";
            if (!prm.hdf5_output)
              write_file_atomically(prm.output_directory + "/fluid.pvd",
                                    pvd.str());
          });
          ++vtu_count;
        }
    }

#define IFED_INSTANTIATE(dim)                                                  \
  template void NavierStokes<dim>::cell_fields(                                \
    std::vector<double> &u,                                                    \
    std::vector<double> &p,                                                    \
    std::vector<double> &w,                                                    \
    std::vector<double> &divergence) const;                                    \
  template void NavierStokes<dim>::write_hdf5(const unsigned int number)       \
    const;                                                                     \
  template void NavierStokes<dim>::write_vtu(const unsigned int number) const; \
  template void NavierStokes<dim>::write_profiles();                           \
  template void NavierStokes<dim>::output(const bool force_vtu);

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace fluid
} // namespace ifed
