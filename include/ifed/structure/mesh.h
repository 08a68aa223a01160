// ifed-heart: building and checking the tetrahedral structure mesh.
#ifndef ifed_structure_mesh_h
#define ifed_structure_mesh_h

#include <deal.II/base/mpi.h>

#include <deal.II/grid/tria.h>

#include <ifed/structure/structure_parameters.h>

#include <set>
#include <string>

namespace ifed
{
  namespace structure
  {
    /**
     * Build the serial (every rank holds it) tetrahedral mesh the parameters
     * name, in metres, globally refined. A .geo file is meshed by gmsh on
     * rank 0 into @p output_directory first.
     */
    void
    build_serial_mesh(const StructureParameters &parameters,
                      const std::string         &output_directory,
                      const MPI_Comm             comm,
                      Triangulation<3>          &tria);

    /**
     * The 2D (plane-strain) meshes: rectangle and annulus, triangles, in
     * metres, globally refined.
     */
    void
    build_serial_mesh(const StructureParameters &parameters,
                      const std::string         &output_directory,
                      const MPI_Comm             comm,
                      Triangulation<2>          &tria);

    /** Boundary ids that occur on the boundary of @p tria. */
    template <int dim>
    std::set<unsigned int>
    boundary_ids_of(const Triangulation<dim> &tria);

    /**
     * Check that every material id of the mesh has a law and that every
     * boundary id a boundary condition or measurement names occurs in the
     * mesh. Throws an InputError naming the parameter and the mesh.
     */
    template <int dim>
    void
    check_mesh_against_parameters(const Triangulation<dim>  &tria,
                                  const StructureParameters &parameters,
                                  const std::string         &mesh_name);
  } // namespace structure
} // namespace ifed

#endif
