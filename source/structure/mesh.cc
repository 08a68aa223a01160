// ifed-heart: structure meshes.
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>

#include <ifed/base/exceptions.h>
#include <ifed/structure/mesh.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace ifed
{
  namespace structure
  {
    namespace
    {
      void
      mesh_with_gmsh(const std::string &geo,
                     const double       size,
                     const std::string &msh,
                     const MPI_Comm     comm)
      {
        int status = 0;
        if (Utilities::MPI::this_mpi_process(comm) == 0)
          {
            std::ostringstream cmd;
            cmd << "gmsh -3 -format msh22 -setnumber h " << size << " '" << geo
                << "' -o '" << msh << ".tmp' > '" << msh << ".log' 2>&1"
                << " && mv '" << msh << ".tmp' '" << msh << "'";
            status = std::system(cmd.str().c_str());
          }
        status = Utilities::MPI::max(status, comm);
        require(status == 0,
                "Structure/Mesh/File: gmsh failed to mesh <" + geo +
                  "> (is the gmsh package installed?); see <" + msh +
                  ".log>");
      }
    } // namespace

    std::set<unsigned int>
    boundary_ids_of(const Triangulation<3> &tria)
    {
      std::set<unsigned int> ids;
      for (const auto &cell : tria.active_cell_iterators())
        for (const auto f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            ids.insert(cell->face(f)->boundary_id());
      return ids;
    }

    void
    build_serial_mesh(const StructureParameters &p,
                      const std::string         &output_directory,
                      const MPI_Comm             comm,
                      Triangulation<3>          &tria)
    {
      if (p.mesh_source == "beam")
        {
          const Point<3> p0;
          const Point<3> p1(p.beam_size[0], p.beam_size[1], p.beam_size[2]);
          std::vector<unsigned int> reps(p.beam_subdivisions.begin(),
                                         p.beam_subdivisions.end());
          GridGenerator::subdivided_hyper_rectangle_with_simplices(tria,
                                                                   reps,
                                                                   p0,
                                                                   p1);
          // colorize = true is not implemented for simplices in 9.4.1: set
          // the ids from the face centres.
          for (const auto &cell : tria.active_cell_iterators())
            for (const auto f : cell->face_indices())
              if (cell->face(f)->at_boundary())
                {
                  const Point<3> c   = cell->face(f)->center();
                  const double   tol = 1e-8 * p.beam_size[0];
                  for (unsigned int d = 0; d < 3; ++d)
                    {
                      if (std::abs(c[d]) < tol)
                        cell->face(f)->set_boundary_id(1 + 2 * d);
                      else if (std::abs(c[d] - p.beam_size[d]) < tol)
                        cell->face(f)->set_boundary_id(2 + 2 * d);
                    }
                }
        }
      else
        {
          std::string msh = p.mesh_file;
          if (msh.size() > 4 && msh.substr(msh.size() - 4) == ".geo")
            {
              msh = output_directory + "/structure_mesh.msh";
              mesh_with_gmsh(p.mesh_file, p.gmsh_mesh_size, msh, comm);
            }
          std::ifstream in(msh);
          require(static_cast<bool>(in),
                  "Structure/Mesh/File: cannot open mesh file <" + msh + ">");
          GridIn<3> grid_in;
          grid_in.attach_triangulation(tria);
          try
            {
              grid_in.read_msh(in);
            }
          catch (const std::exception &e)
            {
              throw InputError("Structure/Mesh/File: cannot read gmsh mesh <" +
                               msh + ">: " + e.what());
            }
          for (const auto &cell : tria.active_cell_iterators())
            require(cell->reference_cell() == ReferenceCells::Tetrahedron,
                    "Structure/Mesh/File: <" + msh +
                      "> holds a cell that is not a tetrahedron");
        }
      if (p.length_unit != 1.0)
        GridTools::scale(p.length_unit, tria);
      tria.refine_global(p.global_refinements);
    }

    void
    check_mesh_against_parameters(const Triangulation<3>    &tria,
                                  const StructureParameters &p,
                                  const std::string         &mesh_name)
    {
      std::set<unsigned int> material_ids;
      for (const auto &cell : tria.active_cell_iterators())
        material_ids.insert(cell->material_id());
      for (const unsigned int id : material_ids)
        require(p.materials.count(id) > 0,
                "mesh <" + mesh_name + "> has material id " +
                  std::to_string(id) +
                  " but no law is given for it: add it to "
                  "Structure/Materials/Material ids and write a subsection "
                  "'Material " +
                  std::to_string(id) + "'");

      const std::set<unsigned int> ids = boundary_ids_of(tria);
      std::string                  present;
      for (const unsigned int id : ids)
        present += (present.empty() ? "" : ", ") + std::to_string(id);
      auto need = [&](const unsigned int id, const std::string &parameter) {
        require(ids.count(id) > 0,
                parameter + ": boundary id " + std::to_string(id) +
                  " does not occur in mesh <" + mesh_name +
                  "> (its boundary ids: " + present + ")");
      };
      const std::string bc = "Structure/Boundary conditions/";
      for (const auto &d : p.dirichlet)
        need(d.first, bc + "Dirichlet");
      for (const auto &d : p.pressure)
        need(d.first, bc + "Pressure");
      for (const auto &d : p.springs)
        need(d.first, bc + "Normal springs");
      if (p.cavity_id >= 0)
        need(p.cavity_id, "Structure/Measurements/Cavity boundary id");
      if (p.fibre_rule == "laplace_transmural")
        {
          need(p.endo_id, "Structure/Fibres/Endocardium boundary id");
          need(p.epi_id, "Structure/Fibres/Epicardium boundary id");
        }
    }
  } // namespace structure
} // namespace ifed
