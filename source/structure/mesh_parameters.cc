// ifed-heart: declaration and parsing of subsection Structure/Mesh.
#include <deal.II/base/utilities.h>

#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/base/units.h>
#include <ifed/structure/structure_parameters.h>

#include <cmath>
#include <fstream>
#include <string>

#include "parameter_helpers.h"

namespace ifed
{
  namespace structure
  {
    using namespace internal;

    void
    StructureParameters::declare_mesh_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("Mesh");
      declare_mesh_source_parameters(prm);
      declare_annulus_and_file_parameters(prm);
      declare_beam_and_reference_parameters(prm);
      prm.leave_subsection();
    }

    void
    StructureParameters::declare_mesh_source_parameters(ParameterHandler &prm)
    {
      prm.declare_entry(
        "Source",
        "beam",
        Patterns::Selection(
          "beam|lv_ellipsoid|lv_layered|file|shell|shell_octant|ball|"
          "rectangle|annulus|ring|disk|polar_disk|"
          "turek_hron"),
        "3D: beam, lv_ellipsoid, lv_layered, file, shell, shell_octant, "
        "ball; 2D (plane "
        "strain, triangles): rectangle, annulus, ring, disk, polar_disk, "
        "file, turek_hron "
        "(the cylinder and beam of Turek & Hron 2006 meshed by gmsh from "
        "mesh/turek_hron.geo with <Mesh size>, in m: material 1 the beam, 2 "
        "the cylinder). "
        "beam: the Land 2015 problem-1 box, hexahedra split "
        "into 5 tetrahedra each; lv_ellipsoid: the Land "
        "2015 truncated ellipsoid meshed by gmsh from "
        "mesh/lv_ellipsoid.geo; lv_layered: the same "
        "ellipsoid as a structured mesh with 2^<Layered "
        "refinements> hexahedral layers through the wall, "
        "each hexahedron split into 24 tetrahedra (boundary "
        "ids 1 endocardium, 2 epicardium, 3 base); file: the "
        "gmsh file <File>; rectangle: the first two "
        "entries of <Beam size> and <Beam subdivisions>, "
        "each quadrilateral split into 2 triangles (boundary "
        "ids x=0: 1, x=L: 2, y=0: 3, y=W: 4); annulus: the "
        "quarter annulus x, y >= 0 between the radii "
        "<Annulus radii> (boundary ids: inner 1, outer 2, "
        "y=0: 3, x=0: 4), P2 nodes on the circles; ring: the "
        "whole annulus around <Annulus centre> (boundary ids: "
        "inner 1, outer 2); disk: the disc of radius the second "
        "entry of <Annulus radii> around <Annulus centre>, "
        "deal.II's 5-quadrilateral ball refined <Global "
        "refinements> times, 8 triangles per quadrilateral "
        "(boundary id 2); polar_disk: the same disc as "
        "concentric rings of near-equilateral triangles of "
        "edge ~<Mesh size> (K = R / Mesh size rounded rings, "
        "ring k with 6k vertices, 6 K^2 triangles; boundary "
        "id 2); shell: the spherical shell between "
        "the radii <Annulus radii> around <Annulus centre>, the "
        "6 hexahedra of a cube-sphere refined <Global "
        "refinements> times on the spheres, 24 tetrahedra per "
        "hexahedron (boundary ids: inner 1, outer 2), P2 nodes "
        "on the spheres; shell_octant: its octant x, y, z >= 0 "
        "(relative to the centre), deal.II's 3 hexahedra refined "
        "<Global refinements> times (boundary ids: inner 1, outer "
        "2, x = 0: 3, y = 0: 4, z = 0: 5); ball: the 3D disk, deal.II's "
        "7-hexahedron "
        "ball refined <Global refinements> times, 24 tetrahedra "
        "per hexahedron (boundary id 2).");
      prm.declare_entry(
        "Shell cells",
        "6",
        Patterns::Selection("6|12|24|48|96|192|384|768|1536"),
        "shell: the hexahedra of deal.II's hyper_shell before refinement "
        "(24, 48 and "
        "192 2^m: one layer through the wall, finer along the spheres).");
    }

    void
    StructureParameters::declare_annulus_and_file_parameters(
      ParameterHandler &prm)
    {
      prm.declare_entry("Annulus centre",
                        "0, 0",
                        Patterns::List(Patterns::Double(), 2, 3),
                        "annulus, ring (x, y), shell (x, y, z): the centre, "
                        "in <Length unit>.");
      prm.declare_entry("Annulus radii",
                        "1, 2",
                        Patterns::List(Patterns::Double(0), 2, 2),
                        "annulus: inner and outer radius, in <Length unit>.");
      prm.declare_entry("Annulus subdivisions",
                        "4, 8",
                        Patterns::List(Patterns::Integer(1), 2, 2),
                        "annulus: quadrilaterals across the wall and along "
                        "the quarter circle (each split into 2 triangles).");
      prm.declare_entry(
        "Ring layers",
        "aligned",
        Patterns::Selection("aligned|staggered"),
        "ring: aligned, the polar grid's quadrilaterals split into 2 right "
        "triangles each; staggered, every other circle of vertices turned by "
        "half a "
        "cell and the bands triangulated by the shorter diagonal "
        "(near-equilateral "
        "triangles when the radial spacing is ~0.87 of the arc).");
      prm.declare_entry("Layered refinements",
                        "1",
                        Patterns::Integer(1, 4),
                        "lv_layered: refinements of the 5-hexahedron half "
                        "shell before it is mapped onto the ellipsoid (r: "
                        "2^r layers through the wall, 5 8^r hexahedra, "
                        "120 8^r tetrahedra).");
      prm.declare_entry(
        "File",
        "",
        Patterns::Anything(),
        "gmsh mesh (.msh v2.2 or v4.1) or geometry (.geo, "
        "meshed by gmsh with <Mesh size>); relative to the "
        "parameter file's folder. Physical volume (2D: surface) tags are "
        "material ids, physical surface (2D: curve) tags boundary ids.");
      prm.declare_entry("File dimension",
                        "3",
                        Patterns::Integer(2, 3),
                        "Source = file: 3 (tetrahedra) or 2 (triangles, a "
                        "plane-strain part).");
      prm.declare_entry("Mesh size",
                        "2",
                        Patterns::Double(0),
                        "gmsh element size for .geo geometries and "
                        "lv_ellipsoid, the triangle edge of polar_disk, in "
                        "<Length unit>.");
    }

    void
    StructureParameters::declare_beam_and_reference_parameters(
      ParameterHandler &prm)
    {
      prm.declare_entry("Beam size",
                        "10, 1, 1",
                        Patterns::List(Patterns::Double(0), 3, 3),
                        "Beam extent in x, y, z, in <Length unit>. Boundary "
                        "ids: x=0: 1, x=L: 2, y=0: 3, y=W: 4, z=0: 5, z=H: 6.");
      prm.declare_entry("Beam origin",
                        "0, 0, 0",
                        Patterns::List(Patterns::Double(), 3, 3),
                        "beam, rectangle: the lower corner, in <Length unit> "
                        "(boundary ids as above, on the "
                        "sides of the shifted box).");
      prm.declare_entry(
        "Material regions",
        "",
        Patterns::Anything(),
        "'id: expression; ...' of x, y (z) in <Length unit>: every cell "
        "whose centre makes "
        "the expression nonzero gets the material id (the last region that "
        "holds it wins; "
        "other cells keep the mesh's), e.g. '1: y < 0.1 || y > 0.9'.");
      prm.declare_entry("Beam subdivisions",
                        "10, 1, 1",
                        Patterns::List(Patterns::Integer(1), 3, 3),
                        "Hexahedra per direction before splitting.");
      prm.declare_entry("Global refinements",
                        "0",
                        Patterns::Integer(0, 6),
                        "Uniform refinements (each splits a tet into 8).");
      prm.declare_entry("Reference gradient",
                        "",
                        Patterns::Anything(),
                        "The gradient G = dX_mesh/dX_ref of the map from the "
                        "stress-free reference "
                        "configuration to the mesh, as dim x dim expressions "
                        "in x, y (z) of the mesh "
                        "point, row by row, separated by ';' (in <Length "
                        "unit>; empty: the mesh is "
                        "the reference). The laws see F G, the force comes "
                        "from the energy per mesh "
                        "volume W(F G) / det G (P G^T / det G), and the "
                        "fibre directions are those "
                        "of the reference: a pre-stressed structure (IBAMR's "
                        "ring example: the strip "
                        "[0, 2 pi R] x [0, w] rolled onto the ring, "
                        "parameters/ring_tension_2d.prm). "
                        "Pointwise volumetric formulation only.");
      prm.declare_entry("Length unit",
                        "mm",
                        Patterns::Selection("mm|m"),
                        "Unit of mesh coordinates and of every length "
                        "parameter of the structure.");
    }

    void
    StructureParameters::parse_mesh_parameters(
      ParameterHandler  &prm,
      const std::string &input_directory)
    {
      prm.enter_subsection("Mesh");
      mesh_source         = prm.get("Source");
      mesh_file           = resolve(prm.get("File"), input_directory);
      file_dimension      = prm.get_integer("File dimension");
      gmsh_mesh_size      = prm.get_double("Mesh size");
      layered_refinements = prm.get_integer("Layered refinements");
      length_unit_name    = prm.get("Length unit");
      reference_gradient  = prm.get("Reference gradient");
      ring_layers         = prm.get("Ring layers");
      length_unit         = (length_unit_name == "mm" ? units::mm : 1.0);
      {
        const auto s = Utilities::split_string_list(prm.get("Beam size"));
        const auto n =
          Utilities::split_string_list(prm.get("Beam subdivisions"));
        for (unsigned int d = 0; d < 3; ++d)
          {
            beam_size[d]         = std::stod(s[d]);
            beam_subdivisions[d] = std::stoi(n[d]);
          }
        const auto o = Utilities::split_string_list(prm.get("Beam origin"));
        for (unsigned int d = 0; d < 3; ++d)
          beam_origin[d] = std::stod(o[d]);
        material_regions.clear();
        for (const auto &kv : split_map(prm.get("Material regions"),
                                        "Structure/Mesh/Material regions"))
          material_regions.emplace_back(
            to_id(kv.first, "Structure/Mesh/Material regions"), kv.second);
      }
      {
        const auto r = Utilities::split_string_list(prm.get("Annulus radii"));
        const auto n =
          Utilities::split_string_list(prm.get("Annulus subdivisions"));
        const auto c = Utilities::split_string_list(prm.get("Annulus centre"));
        for (unsigned int d = 0; d < 2; ++d)
          {
            annulus_radii[d]        = std::stod(r[d]);
            annulus_subdivisions[d] = std::stoi(n[d]);
          }
        for (unsigned int d = 0; d < 3; ++d)
          annulus_centre[d] = d < c.size() ? std::stod(c[d]) : 0.0;
        shell_cells = prm.get_integer("Shell cells");
        require(annulus_radii[0] < annulus_radii[1],
                "Structure/Mesh/Annulus radii: the inner radius must be "
                "smaller than the outer one");
      }
      global_refinements = prm.get_integer("Global refinements");
      complete_and_check_mesh_file();
      prm.leave_subsection();
    }

    void
    StructureParameters::complete_and_check_mesh_file()
    {
      if (mesh_source == "lv_ellipsoid" && mesh_file.empty())
        mesh_file = std::string(IFED_SOURCE_DIR) + "/mesh/lv_ellipsoid.geo";
      if (mesh_source == "turek_hron")
        {
          mesh_file = std::string(IFED_SOURCE_DIR) + "/mesh/turek_hron.geo";
          require(
            length_unit == 1.0,
            "Structure/Mesh/Length unit must be m for Source = turek_hron");
        }
      if (mesh_source == "lv_ellipsoid" || mesh_source == "lv_layered")
        require(std::abs(length_unit - 1e-3) < 1e-15,
                "Structure/Mesh/Length unit must be mm for Source = " +
                  mesh_source +
                  " (the Land ellipsoid, its fibres and curved geometry are "
                  "in mm)");
      if ((mesh_source != "beam" && mesh_source != "lv_layered" &&
           mesh_source != "shell" && mesh_source != "shell_octant" &&
           mesh_source != "ball" && dimension() == 3) ||
          mesh_source == "file")
        {
          require(!mesh_file.empty(),
                  "Structure/Mesh/File: empty, but Source = " + mesh_source +
                    " needs a gmsh .msh or .geo file");
          require(std::ifstream(mesh_file).good(),
                  "Structure/Mesh/File: cannot open mesh file <" + mesh_file +
                    ">");
        }
    }
  } // namespace structure
} // namespace ifed
