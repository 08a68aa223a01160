// ifed-heart: a structure part, the Lagrangian side the solvers and the
// coupling share.
#ifndef ifed_structure_part_h
#define ifed_structure_part_h

#include <deal.II/base/function_parser.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature.h>

#include <deal.II/lac/trilinos_vector.h>

#include <deal.II/distributed/fully_distributed_tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping.h>

#include <ifed/structure/fibres.h>
#include <ifed/structure/material.h>
#include <ifed/structure/structure_parameters.h>

#include <functional>
#include <map>
#include <memory>
#include <vector>

class Epetra_Export;
class Epetra_Import;
class Epetra_Vector;

namespace ifed
{
  namespace structure
  {
    /**
     * A part of the structure (after fiddle's Part, simpler): the mesh
     * (triangles in 2D, tetrahedra in 3D, partitioned by METIS over the
     * ranks), the vector FE_SimplexP of degree 1 or 2, the reference
     * positions X in that FE space (isoparametric: curved P2 geometry where
     * the mesh source has an exact surface), the fibre frames at the
     * quadrature points, the materials by material id, the activation at the
     * part's time, and the nodal-quadrature lumped mass.
     *
     * In 2D the part is a plane-strain slice: F is embedded as a 3x3 tensor
     * with F_33 = 1, so that the one law library serves both dimensions; the
     * forces are per unit depth (N/m).
     *
     * The state (displacement, velocity) belongs to the caller: the
     * quasi-static driver, the FSI integrator. The part only describes.
     */
    template <int dim>
    class Part
    {
    public:
      Part(const StructureParameters &parameters, MPI_Comm comm);
      ~Part();

      /**
       * Partition @p serial (the same mesh on every rank, in metres) and
       * build the DoFs, the reference positions, the mapping, the fibres and
       * the lumped mass. In 3D, a P2 part on the Land ellipsoid gets its
       * curved surfaces (Structure/Discretisation/Curved geometry).
       */
      void
      setup(const Triangulation<dim> &serial);

      /** Set the time of the activation waveforms (s). */
      void
      set_time(double t);
      double
      time() const
      {
        return current_time;
      }

      /** Active fibre strain gamma_f of material @p id at the part's time
       * (prestrain included). */
      double
      active_fibre_strain(unsigned int material_id) const
      {
        return gamma_f.at(material_id);
      }

      /** The law of material @p id; @p isochoric: without U(J) (beta = 0). */
      const Material &
      material(unsigned int material_id, bool isochoric = false) const
      {
        return (isochoric ? isochoric_materials : materials).at(material_id);
      }

      /** Fibre frames at the quadrature points of a locally owned cell. */
      const std::vector<FibreFrame> &
      fibre_frames(
        const typename DoFHandler<dim>::active_cell_iterator &cell) const
      {
        return dim == 3 ? fibres.at(cell->active_cell_index())
                        : frames[cell->active_cell_index()];
      }

      /**
       * G = dX_mesh/dX_ref at the quadrature points of a locally owned cell
       * (Structure/Mesh/Reference gradient), or empty if the mesh is the
       * stress-free reference.
       */
      const std::vector<Tensor<2, dim>> &
      reference_gradients(
        const typename DoFHandler<dim>::active_cell_iterator &cell) const
      {
        static const std::vector<Tensor<2, dim>> none;
        return gradients.empty() ? none : gradients[cell->active_cell_index()];
      }

      /** G at mesh points @p X (m) of Structure/Mesh/Reference gradient; empty
       * when there is none. */
      std::vector<Tensor<2, dim>>
      reference_gradients_at(const std::vector<Point<dim>> &X) const;

      /** The mean fibre direction of a locally owned cell, normalised (for
       * output). */
      Tensor<1, 3>
      mean_fibre_direction(
        const typename DoFHandler<dim>::active_cell_iterator &cell) const
      {
        Tensor<1, 3> f;
        for (const auto &frame : fibre_frames(cell))
          f += frame.f;
        return f.norm() > 0 ? f / f.norm() : f;
      }

      /** The deformed measure of the part (area in 2D, volume in 3D), its
       * centroid and the smallest det F. */
      struct DeformedMeasure
      {
        double     measure = 0;
        Point<dim> centroid;
        double     min_J = 0;
      };

      /** DeformedMeasure at the ghosted displacement @p u, by quadrature()
       * (collective). */
      DeformedMeasure
      deformed_measure(const TrilinosWrappers::MPI::Vector &u) const;

      /** The quadrature of the forces (QGaussSimplex of Quadrature points). */
      const Quadrature<dim> &
      quadrature() const
      {
        return *cell_quadrature;
      }
      const Quadrature<dim - 1> &
      face_quadrature() const
      {
        return *boundary_quadrature;
      }

      /**
       * The nodal quadrature of the element (Wells et al. 2023): a rule at
       * the FE's support points, exact for linear functions, so that the
       * mass matrix it gives is diagonal for P1 and P2 alike. Weights as
       * fractions of the cell measure: P1 1/(dim+1) per vertex; P2
       * triangles 1/19 per vertex and 16/57 per edge, P2 tetrahedra 1/32
       * per vertex and 7/48 per edge (the weights of IBAMR's TRI6/TET10
       * nodal rules, from libMesh).
       */
      static Quadrature<dim>
      nodal_quadrature(unsigned int degree);

      const StructureParameters &parameters;
      const MPI_Comm             comm;

      parallel::fullydistributed::Triangulation<dim> tria;
      std::unique_ptr<FESystem<dim>>                 fe;
      DoFHandler<dim>                                dof_handler;
      IndexSet                                       owned, relevant;
      /** Reference positions X (m) in the displacement space, ghosted. */
      TrilinosWrappers::MPI::Vector reference_position;
      /** The geometry of the reference configuration (MappingFEField of X). */
      std::unique_ptr<Mapping<dim>> mapping;
      /**
       * The lumped (nodal-quadrature) mass matrix of unit density per DoF,
       * m^3 (m^2 per unit depth in 2D): multiply by the density for kg.
       * Owned entries.
       */
      TrilinosWrappers::MPI::Vector lumped_mass;
      /** The component of each local shape function
       * (fe->system_to_component_index). */
      std::vector<unsigned int> component;
      /** The fibre field of a 3D part (every rule); a 2D part has constant
       * frames. */
      FibreField fibres;

      /**
       * The owned cells in order and their DoFs as local indices of the
       * ghosted layout (that of reference_position), cell after cell in each
       * cell's DoF order, which is node by node with a node's components
       * together (index a dim + c): passes over the cells read and add
       * without a global-to-local lookup per DoF.
       */
      struct LocalIndices
      {
        std::vector<typename DoFHandler<dim>::active_cell_iterator> cells;
        std::vector<int>                                            cell_dofs;
      };
      LocalIndices local;

      /**
       * @p v (owned) = the sum over the owned cells of the local vector
       * @p cell_term fills (zeroed before; one entry per cell DoF) from an
       * FEValues of @p rule with values and JxW on the cell: the per-DoF
       * integrals (lumped mass, momentum weights, excess mass). Collective.
       */
      void
      assemble_cell_sums(
        const Quadrature<dim> &rule,
        const std::function<
          void(const typename DoFHandler<dim>::active_cell_iterator &,
               const FEValues<dim, dim> &,
               Vector<double> &)>     &cell_term,
        TrilinosWrappers::MPI::Vector &v) const;

      /** @p ghosted = @p owned with the ghost entries from their owners (one
       * import plan for all vectors). */
      void
      import_ghosts(const TrilinosWrappers::MPI::Vector &owned,
                    TrilinosWrappers::MPI::Vector       &ghosted) const;
      /** @p owned = the sums over the ranks of @p ghosted_sums (on the ghosted
       * layout), entry by entry. */
      void
      export_sums(const Epetra_Vector           &ghosted_sums,
                  TrilinosWrappers::MPI::Vector &owned) const;

    private:
      void
      setup_reference_position();
      void
      setup_fibres();
      void
      setup_lumped_mass();
      void
      setup_reference_gradients();
      void
      setup_local_indices();

      std::unique_ptr<Quadrature<dim>>     cell_quadrature;
      std::unique_ptr<Quadrature<dim - 1>> boundary_quadrature;
      std::map<unsigned int, Material>     materials, isochoric_materials;
      std::map<unsigned int, double>       gamma_f;
      std::vector<std::vector<FibreFrame>> frames;
      std::vector<std::vector<Tensor<2, dim>>>
        gradients; ///< by active cell (owned cells filled)
      std::unique_ptr<FunctionParser<dim>>
             gradient_function; ///< G(X / length unit), row by row
      double current_time = 0;
      std::unique_ptr<Epetra_Import> owned_to_ghosted;
      std::unique_ptr<Epetra_Export> ghosted_to_owned;
    };
  } // namespace structure
} // namespace ifed

#endif
