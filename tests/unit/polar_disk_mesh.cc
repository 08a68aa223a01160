// The polar_disk mesh source (concentric rings of triangles) against what
// its documentation promises, for K = 1, 2, 5, 13 rings (Mesh size = R/K):
//  - 6 K^2 triangles, 1 + 3 K (K + 1) vertices, 6 K boundary faces, all with
//    boundary id 2, every vertex of the boundary on the circle;
//  - the triangles tile the inscribed polygon of 6K sides exactly: their
//    areas (each positive: counter-clockwise) sum to 3K R^2 sin(pi/(3K));
//  - no obtuse or thin triangle: every angle lies in [40, 90] degrees and
//    every edge between 0.95 and 1.5 R/K (the ring spacing R/K, the arcs
//    pi R/(3K), and the diagonals of the bands between them, at most
//    sqrt(1 + (pi/3)^2) = 1.45 R/K); walking the rings by angle alone (without
//    the shorter diagonal) gives 30 and 120 degrees and fails.
// Tolerance 1e-13 relative for the area: a sum of 6K^2 terms of round-off
// 1e-16 each.
#include <deal.II/grid/tria.h>

#include <ifed/structure/mesh.h>

#include <cmath>

#include "../tests.h"

using namespace dealii;

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  ifed_tests::initlog();
  const double pi = 3.14159265358979323846, R = 0.2;
  for (const unsigned int K : {1u, 2u, 5u, 13u})
    {
      ifed::structure::StructureParameters p;
      p.mesh_source    = "polar_disk";
      p.annulus_radii  = {{0.0, R}};
      p.annulus_centre = {{0.6, 0.5, 0.0}};
      p.gmsh_mesh_size = R / K;
      p.length_unit    = 1.0;
      Triangulation<2> tria;
      ifed::structure::build_serial_mesh(p, "", MPI_COMM_WORLD, tria);

      const Point<2> centre(0.6, 0.5);
      double         area = 0, min_area = 1e300, min_angle = 180, max_angle = 0,
             min_edge = 1e300, max_edge = 0;
      unsigned int boundary_faces = 0, wrong_ids = 0, off_circle = 0;
      for (const auto &cell : tria.active_cell_iterators())
        {
          const Tensor<1, 2> a = cell->vertex(1) - cell->vertex(0),
                             b = cell->vertex(2) - cell->vertex(0);
          const double A       = 0.5 * (a[0] * b[1] - a[1] * b[0]);
          area += A;
          min_area = std::min(min_area, A);
          for (unsigned int v = 0; v < 3; ++v)
            {
              const Tensor<1, 2> e1 =
                cell->vertex((v + 1) % 3) - cell->vertex(v);
              const Tensor<1, 2> e2 =
                cell->vertex((v + 2) % 3) - cell->vertex(v);
              const double angle =
                std::acos(e1 * e2 / (e1.norm() * e2.norm())) * 180 / pi;
              min_angle = std::min(min_angle, angle);
              max_angle = std::max(max_angle, angle);
              min_edge  = std::min(min_edge, e1.norm() * K / R);
              max_edge  = std::max(max_edge, e1.norm() * K / R);
            }
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              {
                ++boundary_faces;
                wrong_ids += cell->face(f)->boundary_id() != 2;
                for (unsigned int v = 0; v < 2; ++v)
                  off_circle +=
                    std::abs((cell->face(f)->vertex(v) - centre).norm() - R) >
                    1e-14;
              }
        }
      const double polygon = 3.0 * K * R * R * std::sin(pi / (3.0 * K));
      const auto   yes     = [](const bool ok) { return ifed_tests::yes(ok); };
      deallog << "K = " << K << ": cells " << tria.n_active_cells() << " (6K^2 "
              << yes(tria.n_active_cells() == 6 * K * K) << "), vertices "
              << tria.n_vertices() << " (1 + 3K(K+1) "
              << yes(tria.n_vertices() == 1 + 3 * K * (K + 1))
              << "), boundary faces " << boundary_faces << " (6K "
              << yes(boundary_faces == 6 * K) << ", id 2 "
              << yes(wrong_ids == 0) << ", on the circle "
              << yes(off_circle == 0) << ")" << std::endl;
      deallog << "  area = inscribed polygon "
              << yes(std::abs(area - polygon) < 1e-13 * polygon)
              << ", counter-clockwise " << yes(min_area > 0)
              << ", angles in [40, 90] "
              << yes(min_angle >= 40 && max_angle <= 90 + 1e-12)
              << ", edges in [0.95, 1.5] R/K "
              << yes(min_edge >= 0.95 && max_edge <= 1.5) << std::endl;
      deallog << "  angles " << min_angle << " .. " << max_angle
              << " degrees, edges " << min_edge << " .. " << max_edge << " R/K"
              << std::endl;
    }
}
