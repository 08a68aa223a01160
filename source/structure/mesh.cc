// ifed-heart: structure meshes.
#include <deal.II/base/function_parser.h>
#include <deal.II/base/mpi.h>

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria.h>

#include <ifed/base/exceptions.h>
#include <ifed/structure/land_ellipsoid.h>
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
                     const MPI_Comm     comm,
                     const int          dim)
      {
        int status = 0;
        if (Utilities::MPI::this_mpi_process(comm) == 0)
          {
            std::ostringstream cmd;
            cmd << "gmsh -" << dim << " -format msh22 -setnumber h " << size
                << " '" << geo << "' -o '" << msh << ".tmp' > '" << msh
                << ".log' 2>&1"
                << " && mv '" << msh << ".tmp' '" << msh << "'";
            status = std::system(cmd.str().c_str());
          }
        status = Utilities::MPI::max(status, comm);
        require(status == 0,
                "Structure/Mesh/File: gmsh failed to mesh <" + geo +
                  "> (is the gmsh package installed?); see <" + msh + ".log>");
      }

      /**
       * The beam (3D) or rectangle (2D): the first dim entries of Beam size and
       * Beam subdivisions, simplices; boundary ids x=0: 1, x=L: 2, y=0: 3, ...
       * (colorize = true is not implemented for simplices in 9.4.1: the ids
       * come from the face centres).
       */
      template <int dim>
      void
      build_box(const StructureParameters &p, Triangulation<dim> &tria)
      {
        Point<dim>                p0, p1;
        std::vector<unsigned int> reps(dim);
        for (unsigned int d = 0; d < dim; ++d)
          {
            p0[d]   = p.beam_origin[d];
            p1[d]   = p.beam_origin[d] + p.beam_size[d];
            reps[d] = p.beam_subdivisions[d];
          }
        GridGenerator::subdivided_hyper_rectangle_with_simplices(tria,
                                                                 reps,
                                                                 p0,
                                                                 p1);
        for (const auto &cell : tria.active_cell_iterators())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              {
                const Point<dim> c   = cell->face(f)->center();
                const double     tol = 1e-8 * p.beam_size[0];
                for (unsigned int d = 0; d < dim; ++d)
                  {
                    if (std::abs(c[d] - p0[d]) < tol)
                      cell->face(f)->set_boundary_id(1 + 2 * d);
                    else if (std::abs(c[d] - p1[d]) < tol)
                      cell->face(f)->set_boundary_id(2 + 2 * d);
                  }
              }
      }

      /**
       * Triangles between an inner circle of @p n_a vertices from index @p a0
       * (n_a = 1: the centre) and an outer one of @p n_b from @p b0, both in
       * counter-clockwise order: each step closes a triangle with the next
       * vertex of one circle, the one whose new diagonal is shorter (as
       * Delaunay would), so any counts and angular offsets give well-shaped
       * triangles.
       */
      void
      triangulate_band(const std::vector<Point<2>> &vertices,
                       const unsigned int           a0,
                       const unsigned int           n_a,
                       const unsigned int           b0,
                       const unsigned int           n_b,
                       std::vector<CellData<2>>    &cells)
      {
        const auto triangle =
          [&](unsigned int a, unsigned int b, unsigned int c) {
            CellData<2> t(3);
            t.vertices = {a, b, c};
            cells.push_back(t);
          };
        const auto         a     = [&](unsigned int i) { return a0 + i % n_a; };
        const auto         b     = [&](unsigned int j) { return b0 + j % n_b; };
        const unsigned int i_end = n_a == 1 ? 0 : n_a;
        unsigned int       i = 0, j = 0;
        while (i < i_end || j < n_b)
          {
            const bool outer =
              i == i_end ||
              (j < n_b && vertices[a(i)].distance(vertices[b(j + 1)]) <=
                            vertices[a(i + 1)].distance(vertices[b(j)]));
            if (outer)
              triangle(a(i), b(j), b(j + 1)), ++j;
            else
              triangle(a(i), b(j), a(i + 1)), ++i;
          }
      }

      /**
       * The disc of radius R = <Annulus radii>[1] as K concentric rings of
       * vertices (ring k at radius k R / K with 6k vertices, the centre as
       * ring 0); the band between two rings is triangulated by walking both
       * rings in angle, the shorter diagonal first, so every triangle is
       * near-equilateral. Boundary id 2 on the circle.
       */
      void
      build_polar_disk(const StructureParameters &p, Triangulation<2> &tria)
      {
        const double pi = 3.14159265358979323846;
        const double R  = p.annulus_radii[1];
        require(R > 0,
                "Structure/Mesh/Annulus radii: polar_disk needs a positive "
                "outer radius");
        require(p.gmsh_mesh_size > 0 && p.gmsh_mesh_size <= R,
                "Structure/Mesh/Mesh size = " +
                  std::to_string(p.gmsh_mesh_size) +
                  ": polar_disk needs an edge length in (0, R]");
        const unsigned int K =
          std::max(1u, (unsigned int)std::lround(R / p.gmsh_mesh_size));
        require(K <= 2000,
                "Structure/Mesh/Mesh size: polar_disk would need more than "
                "2000 rings");
        const Point<2>        centre(p.annulus_centre[0], p.annulus_centre[1]);
        std::vector<Point<2>> vertices{centre};
        std::vector<unsigned int> ring_start{0, 1};
        for (unsigned int k = 1; k <= K; ++k)
          {
            for (unsigned int j = 0; j < 6 * k; ++j)
              {
                const double r = R * k / K, t = 2 * pi * j / (6 * k);
                vertices.push_back(centre +
                                   Point<2>(r * std::cos(t), r * std::sin(t)));
              }
            ring_start.push_back(ring_start.back() + 6 * k);
          }
        std::vector<CellData<2>> cells;
        for (unsigned int k = 0; k < K; ++k)
          triangulate_band(vertices,
                           ring_start[k],
                           k == 0 ? 1 : 6 * k,
                           ring_start[k + 1],
                           6 * (k + 1),
                           cells);
        tria.create_triangulation(vertices, cells, SubCellData());
        for (const auto &cell : tria.active_cell_iterators())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              cell->face(f)->set_boundary_id(2);
      }

      /**
       * Structure/Mesh/File: a gmsh mesh, or a .geo geometry meshed by gmsh
       * into the output directory; simplices only.
       */
      template <int dim>
      void
      read_gmsh(const StructureParameters &p,
                const std::string         &output_directory,
                const MPI_Comm             comm,
                Triangulation<dim>        &tria)
      {
        std::string msh = p.mesh_file;
        if (msh.size() > 4 && msh.substr(msh.size() - 4) == ".geo")
          {
            msh = output_directory + "/structure_mesh.msh";
            mesh_with_gmsh(p.mesh_file, p.gmsh_mesh_size, msh, comm, dim);
          }
        std::ifstream in(msh);
        require(static_cast<bool>(in),
                "Structure/Mesh/File: cannot open mesh file <" + msh + ">");
        GridIn<dim> grid_in;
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
          require(cell->reference_cell() == ReferenceCells::get_simplex<dim>(),
                  "Structure/Mesh/File: <" + msh +
                    "> holds a cell that is not a " +
                    (dim == 2 ? "triangle" : "tetrahedron"));
      }

      /** Structure/Mesh/Material regions on the built mesh (coordinates in m).
       */
      template <int dim>
      void
      assign_material_regions(const StructureParameters &p,
                              Triangulation<dim>        &tria)
      {
        const std::string where = "Structure/Mesh/Material regions";
        for (const auto &[id, expression] : p.material_regions)
          {
            FunctionParser<dim> f(1);
            try
              {
                f.initialize(dim == 2 ? "x,y" : "x,y,z", expression, {});
              }
            catch (...)
              {
                throw InputError(where + ": cannot parse <" + expression +
                                 "> (an expression of " +
                                 (dim == 2 ? "x, y" : "x, y, z") + ")");
              }
            for (const auto &cell : tria.active_cell_iterators())
              if (f.value(Point<dim>(cell->center() / p.length_unit)) != 0)
                cell->set_material_id(id);
          }
      }
      void
      build_shell(const StructureParameters &p, Triangulation<3> &tria)
      {
        // a cube-sphere shell of hexahedra, refined on its spheres, then
        // 24 tetrahedra per hexahedron; the ids from the vertex radii
        const Point<3>   centre(p.annulus_centre[0],
                              p.annulus_centre[1],
                              p.annulus_centre[2]);
        const double     Ri = p.annulus_radii[0], Ro = p.annulus_radii[1];
        Triangulation<3> hex;
        GridGenerator::hyper_shell(hex, centre, Ri, Ro, p.shell_cells);
        hex.refine_global(p.global_refinements);
        GridGenerator::convert_hypercube_to_simplex_mesh(hex, tria);
        for (const auto &cell : tria.active_cell_iterators())
          {
            cell->set_material_id(0);
            for (const auto f : cell->face_indices())
              if (cell->face(f)->at_boundary())
                {
                  // nearer the inner sphere than the outer one (the face
                  // centres the conversion adds lie a little inside)
                  bool inner = true;
                  for (const auto v : cell->face(f)->vertex_indices())
                    inner =
                      inner && (cell->face(f)->vertex(v) - centre).norm() <
                                 0.5 * (Ri + Ro);
                  cell->face(f)->set_boundary_id(inner ? 1 : 2);
                }
          }
      }

      void
      build_shell_octant(const StructureParameters &p, Triangulation<3> &tria)
      {
        // the octant x, y, z >= 0 of the shell, three cube-sphere
        // hexahedra refined on the spheres, 24 tetrahedra per hexahedron;
        // the face-centre vertices the conversion adds on the spheres moved
        // onto them, the ids from the vertices
        const Point<3>   centre(p.annulus_centre[0],
                              p.annulus_centre[1],
                              p.annulus_centre[2]);
        const double     Ri = p.annulus_radii[0], Ro = p.annulus_radii[1];
        Triangulation<3> hex;
        GridGenerator::quarter_hyper_shell(hex, centre, Ri, Ro);
        hex.refine_global(p.global_refinements);
        GridGenerator::convert_hypercube_to_simplex_mesh(hex, tria);
        tria.reset_all_manifolds();
        tria.set_all_manifold_ids(numbers::flat_manifold_id);
        const double tol = 1e-10 * Ro;
        for (const auto &cell : tria.active_cell_iterators())
          {
            cell->set_material_id(0);
            for (const auto f : cell->face_indices())
              if (cell->face(f)->at_boundary())
                {
                  const auto face = cell->face(f);
                  // a symmetry plane x = 0 (id 3), y = 0 (4) or z = 0 (5)
                  int plane = -1;
                  for (unsigned int d = 0; d < 3; ++d)
                    {
                      bool on = true;
                      for (const auto v : face->vertex_indices())
                        on =
                          on && std::abs(face->vertex(v)[d] - centre[d]) < tol;
                      if (on)
                        plane = d;
                    }
                  if (plane >= 0)
                    {
                      face->set_boundary_id(3 + plane);
                      continue;
                    }
                  bool inner = true;
                  for (const auto v : face->vertex_indices())
                    inner = inner &&
                            (face->vertex(v) - centre).norm() < 0.5 * (Ri + Ro);
                  face->set_boundary_id(inner ? 1 : 2);
                  const double R = inner ? Ri : Ro;
                  for (const auto v : face->vertex_indices())
                    face->vertex(v) =
                      centre + (face->vertex(v) - centre) *
                                 (R / (face->vertex(v) - centre).norm());
                }
          }
      }

      void
      build_ball(const StructureParameters &p, Triangulation<3> &tria)
      {
        // deal.II's ball refined on its sphere, 24 tetrahedra per
        // hexahedron, boundary id 2 (the outer radius)
        const Point<3>   centre(p.annulus_centre[0],
                              p.annulus_centre[1],
                              p.annulus_centre[2]);
        Triangulation<3> hex;
        GridGenerator::hyper_ball(hex, centre, p.annulus_radii[1]);
        hex.refine_global(p.global_refinements);
        GridGenerator::convert_hypercube_to_simplex_mesh(hex, tria);
        for (const auto &cell : tria.active_cell_iterators())
          {
            cell->set_material_id(0);
            for (const auto f : cell->face_indices())
              if (cell->face(f)->at_boundary())
                cell->face(f)->set_boundary_id(2);
          }
      }

      void
      move_curved_boundary_vertices_onto_spheres(Triangulation<3> &tria)
      {
        std::vector<bool> moved(tria.n_vertices(), false);
        for (const auto &cell : tria.active_cell_iterators())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              {
                const auto face        = cell->face(f);
                bool       base        = true;
                double     mean_radius = 0;
                for (const auto v : face->vertex_indices())
                  {
                    base = base && std::abs(face->vertex(v)[0]) < 1e-12;
                    mean_radius += face->vertex(v).norm() / face->n_vertices();
                  }
                if (base)
                  continue;
                const double radius = mean_radius < 1.5 ? 1.0 : 2.0;
                for (const auto v : face->vertex_indices())
                  if (!moved[face->vertex_index(v)])
                    {
                      Point<3> &q = face->vertex(v);
                      q *= radius / q.norm();
                      moved[face->vertex_index(v)] = true;
                    }
              }
      }

      void
      map_half_shell_onto_land_ellipsoid(Triangulation<3> &tria)
      {
        GridTools::transform(
          [](const Point<3> &q) {
            const double r  = q.norm();
            const double t  = std::min(std::max(r - 1.0, 0.0), 1.0);
            const double rs = land_ellipsoid::short_axis_mm(t),
                         rl = land_ellipsoid::long_axis_mm(t);
            const double dx = std::min(std::max(q[0] / r, -1.0), 1.0);
            const double s  = std::acos(dx); // 0 at the apex, pi/2 at the base
            const double pi = 3.14159265358979323846;
            const double u =
              -pi +
              (s / (pi / 2)) * (pi - std::acos(land_ellipsoid::base_z_mm / rl));
            const double sn = std::sin(s);
            // sin(u)/sin(s) stays finite at the apex (both vanish linearly)
            const double ratio =
              sn > 1e-12
                ? std::sin(u) / sn
                : -(pi - std::acos(land_ellipsoid::base_z_mm / rl)) / (pi / 2);
            // (q[2], q[1]) rather than (q[1], q[2]): keeps the orientation
            // positive
            return Point<3>(rs * ratio * q[2] / r,
                            rs * ratio * q[1] / r,
                            rl * std::cos(u));
          },
          tria);
      }

      void
      set_land_ellipsoid_boundary_ids(Triangulation<3> &tria)
      {
        // boundary ids from the vertices, which lie exactly on the two
        // ellipsoids (they came from the two spheres) or on the base plane
        auto on = [](const Point<3> &v, const double a, const double c) {
          return std::abs(std::sqrt((v[0] * v[0] + v[1] * v[1]) / (a * a) +
                                    v[2] * v[2] / (c * c)) -
                          1) < 1e-9;
        };
        for (const auto &cell : tria.active_cell_iterators())
          {
            cell->set_material_id(0);
            for (const auto f : cell->face_indices())
              if (cell->face(f)->at_boundary())
                {
                  bool endo = true, epi = true;
                  for (const auto v : cell->face(f)->vertex_indices())
                    {
                      endo = endo && on(cell->face(f)->vertex(v),
                                        land_ellipsoid::short_axis_mm(0),
                                        land_ellipsoid::long_axis_mm(0));
                      epi  = epi && on(cell->face(f)->vertex(v),
                                      land_ellipsoid::short_axis_mm(1),
                                      land_ellipsoid::long_axis_mm(1));
                    }
                  cell->face(f)->set_boundary_id(endo ? 1 : epi ? 2 : 3);
                }
          }
      }

      void
      build_lv_layered(const StructureParameters &p, Triangulation<3> &tria)
      {
        // The Land 2015 truncated ellipsoid, structured: a half shell
        // (x >= 0, radii 1 and 2, SphericalManifold) refined, then mapped
        // onto the ellipsoidal shell: radius r -> transmural t = r - 1,
        // angle s from +x -> u from -pi (apex) to the base z = 5 mm,
        // x = rs(t) sin u cos(phi), y = rs(t) sin u sin(phi), z = rl(t) cos u
        // with rs = 7 + 3t, rl = 17 + 3t (mm); then 24 tets per hex.
        Triangulation<3> hex;
        GridGenerator::half_hyper_shell(hex, Point<3>(), 1.0, 2.0, 0, false);
        hex.refine_global(p.layered_refinements);
        // 24 tets per hex. The conversion puts some new face-centre
        // vertices on the straight hex face, up to 1.6 % inside the
        // sphere: move every vertex of a curved boundary face back onto
        // its sphere (radius 1 or 2; the base faces lie in the plane
        // x = 0 and stay there), so that the endo- and epicardial
        // vertices lie exactly on their ellipsoids after the map below.
        GridGenerator::convert_hypercube_to_simplex_mesh(hex, tria);
        tria.reset_all_manifolds();
        tria.set_all_manifold_ids(numbers::flat_manifold_id);
        move_curved_boundary_vertices_onto_spheres(tria);
        map_half_shell_onto_land_ellipsoid(tria);
        set_land_ellipsoid_boundary_ids(tria);
      }

      void
      build_annulus(const StructureParameters &p, Triangulation<2> &tria)
      {
        // a polar grid (r, theta) in [R_i, R_o] x [0, pi/2], 2 triangles per
        // quadrilateral, mapped to (r cos theta, r sin theta): the vertices
        // lie on the circles (P2 nodes are moved onto them by the part)
        const double pi = 3.14159265358979323846;
        // (Global refinements multiply the subdivisions, so that new
        // vertices lie on the circles too.)
        const double       Ri = p.annulus_radii[0], Ro = p.annulus_radii[1];
        const unsigned int k = 1u << p.global_refinements;
        GridGenerator::subdivided_hyper_rectangle_with_simplices(
          tria,
          {k * p.annulus_subdivisions[0], k * p.annulus_subdivisions[1]},
          Point<2>(Ri, 0),
          Point<2>(Ro, pi / 2));
        const Point<2> centre(p.annulus_centre[0], p.annulus_centre[1]);
        GridTools::transform(
          [&](const Point<2> &q) {
            return centre +
                   Point<2>(q[0] * std::cos(q[1]), q[0] * std::sin(q[1]));
          },
          tria);
        const double tol = 1e-10 * Ro;
        for (const auto &cell : tria.active_cell_iterators())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              {
                const Tensor<1, 2> a  = cell->face(f)->vertex(0) - centre,
                                   b  = cell->face(f)->vertex(1) - centre;
                types::boundary_id id = 0;
                if (std::abs(a.norm() - Ri) < tol &&
                    std::abs(b.norm() - Ri) < tol)
                  id = 1;
                else if (std::abs(a.norm() - Ro) < tol &&
                         std::abs(b.norm() - Ro) < tol)
                  id = 2;
                else if (std::abs(a[1]) < tol && std::abs(b[1]) < tol)
                  id = 3;
                else if (std::abs(a[0]) < tol && std::abs(b[0]) < tol)
                  id = 4;
                cell->face(f)->set_boundary_id(id);
              }
      }

      void
      set_ring_boundary_ids(Triangulation<2> &tria,
                            const Point<2>   &centre,
                            const double      Ri,
                            const double      Ro)
      {
        const double tol = 1e-10 * Ro;
        for (const auto &cell : tria.active_cell_iterators())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              {
                const double ra = (cell->face(f)->vertex(0) - centre).norm();
                cell->face(f)->set_boundary_id(std::abs(ra - Ri) < tol ? 1 : 2);
              }
      }

      void
      build_ring(const StructureParameters &p, Triangulation<2> &tria)
      {
        // the polar grid of the whole annulus, its vertices shared across
        // theta = 0 = 2 pi: built from vertex and cell lists
        const double       pi = 3.14159265358979323846;
        const double       Ri = p.annulus_radii[0], Ro = p.annulus_radii[1];
        const unsigned int k  = 1u << p.global_refinements;
        const unsigned int nr = k * p.annulus_subdivisions[0],
                           nt = k * p.annulus_subdivisions[1];
        require(nt >= 3,
                "Structure/Mesh/Annulus subdivisions: a ring needs at least "
                "3 along the circle");
        const Point<2>        centre(p.annulus_centre[0], p.annulus_centre[1]);
        std::vector<Point<2>> vertices;
        std::vector<CellData<2>> cells;
        if (p.ring_layers == "staggered")
          {
            // circle ir turned by half a cell for odd ir: near-equilateral
            // triangles when the radial spacing is ~0.87 of the arc
            for (unsigned int ir = 0; ir <= nr; ++ir)
              for (unsigned int it = 0; it < nt; ++it)
                {
                  const double r = Ri + (Ro - Ri) * ir / nr,
                               t = 2 * pi * (it + 0.5 * (ir % 2)) / nt;
                  vertices.push_back(
                    centre + Point<2>(r * std::cos(t), r * std::sin(t)));
                }
            for (unsigned int ir = 0; ir < nr; ++ir)
              triangulate_band(vertices, ir * nt, nt, (ir + 1) * nt, nt, cells);
          }
        else
          {
            for (unsigned int it = 0; it < nt; ++it)
              for (unsigned int ir = 0; ir <= nr; ++ir)
                {
                  const double r = Ri + (Ro - Ri) * ir / nr,
                               t = 2 * pi * it / nt;
                  vertices.push_back(
                    centre + Point<2>(r * std::cos(t), r * std::sin(t)));
                }
            const auto index = [&](unsigned int ir, unsigned int it) {
              return (it % nt) * (nr + 1) + ir;
            };
            for (unsigned int it = 0; it < nt; ++it)
              for (unsigned int ir = 0; ir < nr; ++ir)
                {
                  // two triangles per quadrilateral, counter-clockwise
                  CellData<2> a(3), b(3);
                  a.vertices = {index(ir, it),
                                index(ir + 1, it),
                                index(ir + 1, it + 1)};
                  b.vertices = {index(ir, it),
                                index(ir + 1, it + 1),
                                index(ir, it + 1)};
                  cells.push_back(a);
                  cells.push_back(b);
                }
          }
        tria.create_triangulation(vertices, cells, SubCellData());
        set_ring_boundary_ids(tria, centre, Ri, Ro);
      }

      void
      build_disk(const StructureParameters &p, Triangulation<2> &tria)
      {
        // deal.II's ball, refined on its circle, 8 triangles per
        // quadrilateral; the P2 nodes on the circle are moved onto it by
        // the part (boundary id 2: the outer radius)
        const Point<2>   centre(p.annulus_centre[0], p.annulus_centre[1]);
        Triangulation<2> quads;
        GridGenerator::hyper_ball(quads, centre, p.annulus_radii[1]);
        quads.refine_global(p.global_refinements);
        GridGenerator::convert_hypercube_to_simplex_mesh(quads, tria);
        for (const auto &cell : tria.active_cell_iterators())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              cell->face(f)->set_boundary_id(2);
      }

    } // namespace

    template <int dim>
    std::set<unsigned int>
    boundary_ids_of(const Triangulation<dim> &tria)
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
          build_box(p, tria);
        }
      else if (p.mesh_source == "shell")
        build_shell(p, tria);
      else if (p.mesh_source == "shell_octant")
        build_shell_octant(p, tria);
      else if (p.mesh_source == "ball")
        build_ball(p, tria);
      else if (p.mesh_source == "lv_layered")
        build_lv_layered(p, tria);
      else
        read_gmsh(p, output_directory, comm, tria);
      if (p.length_unit != 1.0)
        GridTools::scale(p.length_unit, tria);
      if (p.mesh_source != "shell" && p.mesh_source != "shell_octant" &&
          p.mesh_source != "ball") // refined on their spheres above
        tria.refine_global(p.global_refinements);
      assign_material_regions(p, tria);
    }

    void
    build_serial_mesh(const StructureParameters &p,
                      const std::string         &output_directory,
                      const MPI_Comm             comm,
                      Triangulation<2>          &tria)
    {
      if (p.mesh_source == "rectangle")
        {
          build_box(p, tria);
        }
      else if (p.mesh_source == "file" || p.mesh_source == "turek_hron")
        read_gmsh(p, output_directory, comm, tria);
      else if (p.mesh_source == "annulus")
        build_annulus(p, tria);
      else if (p.mesh_source == "ring")
        build_ring(p, tria);
      else if (p.mesh_source == "disk")
        build_disk(p, tria);
      else if (p.mesh_source == "polar_disk")
        build_polar_disk(p, tria);
      else
        throw InputError("Structure/Mesh/Source = " + p.mesh_source +
                         " is not a 2D mesh source");
      if (p.length_unit != 1.0)
        GridTools::scale(p.length_unit, tria);
      if (p.mesh_source == "rectangle")
        tria.refine_global(p.global_refinements);
      assign_material_regions(p, tria);
    }

    template <int dim>
    void
    check_mesh_against_parameters(const Triangulation<dim>  &tria,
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
      for (const auto *m : {&p.tethers, &p.body_damping})
        for (const auto &d : *m)
          require(material_ids.count(d.first) > 0,
                  bc + (m == &p.tethers ? "Tethers" : "Body damping") +
                    ": material id " + std::to_string(d.first) +
                    " does not occur in mesh <" + mesh_name + ">");
      if (p.cavity_id >= 0)
        need(p.cavity_id, "Structure/Measurements/Cavity boundary id");
      if (p.fibre_rule == "laplace_transmural")
        {
          need(p.endo_id, "Structure/Fibres/Endocardium boundary id");
          need(p.epi_id, "Structure/Fibres/Epicardium boundary id");
        }
    }
    template std::set<unsigned int>
    boundary_ids_of(const Triangulation<2> &);
    template std::set<unsigned int>
    boundary_ids_of(const Triangulation<3> &);
    template void
    check_mesh_against_parameters(const Triangulation<2> &,
                                  const StructureParameters &,
                                  const std::string &);
    template void
    check_mesh_against_parameters(const Triangulation<3> &,
                                  const StructureParameters &,
                                  const std::string &);
  } // namespace structure
} // namespace ifed
