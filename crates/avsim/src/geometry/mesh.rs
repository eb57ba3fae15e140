//! An indexed triangle mesh with one material per triangle, in metres, y up.

use super::material::Material;
use crate::error::{Error, Result};
use crate::math::{Aabb, Vec3};

/// Which axis of a mesh file points up. avsim is y-up; z-up meshes (Replica's `mesh.ply`)
/// are rotated at load time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum UpAxis {
    /// The file is already y-up (OBJ and glTF convention).
    #[default]
    Y,
    /// The file is z-up: rotate −90° about x so that +z becomes +y.
    Z,
}

impl std::str::FromStr for UpAxis {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "y" | "Y" => Ok(UpAxis::Y),
            "z" | "Z" => Ok(UpAxis::Z),
            _ => Err(Error::invalid("up_axis", format!("'{s}'"), "expected 'y' or 'z'")),
        }
    }
}

/// An indexed triangle mesh with a material per triangle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions in metres.
    pub positions: Vec<Vec3>,
    /// Vertex indices, counter-clockwise seen from the front face.
    pub triangles: Vec<[u32; 3]>,
    /// Index into [`TriangleMesh::materials`] for each triangle.
    pub triangle_materials: Vec<u16>,
    /// The material table.
    pub materials: Vec<Material>,
    /// Optional per-vertex colour, linear RGB in [0, 1] (PLY files carry these).
    pub vertex_colors: Option<Vec<[f32; 3]>>,
}

impl TriangleMesh {
    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.triangles.len()
    }

    /// Bounding box of all vertices.
    pub fn bounds(&self) -> Aabb {
        let mut b = Aabb::EMPTY;
        for &p in &self.positions {
            b.grow(p);
        }
        b
    }

    /// Adds `material` to the table (reusing an equal entry) and returns its index.
    pub fn add_material(&mut self, material: Material) -> u16 {
        if let Some(i) = self.materials.iter().position(|m| *m == material) {
            return i as u16;
        }
        self.materials.push(material);
        (self.materials.len() - 1) as u16
    }

    /// Appends one triangle with the given material index.
    pub fn push_triangle(&mut self, a: Vec3, b: Vec3, c: Vec3, material: u16) {
        let base = self.positions.len() as u32;
        self.positions.extend([a, b, c]);
        if let Some(colors) = &mut self.vertex_colors {
            colors.extend([[1.0; 3]; 3]);
        }
        self.triangles.push([base, base + 1, base + 2]);
        self.triangle_materials.push(material);
    }

    /// Appends a planar quad `a b c d` (counter-clockwise seen from the front) as two triangles.
    pub fn push_quad(&mut self, a: Vec3, b: Vec3, c: Vec3, d: Vec3, material: u16) {
        let base = self.positions.len() as u32;
        self.positions.extend([a, b, c, d]);
        if let Some(colors) = &mut self.vertex_colors {
            colors.extend([[1.0; 3]; 4]);
        }
        self.triangles.push([base, base + 1, base + 2]);
        self.triangles.push([base, base + 2, base + 3]);
        self.triangle_materials.extend([material, material]);
    }

    /// Appends the six outward-facing faces of the box `[min, max]`.
    pub fn push_box(&mut self, min: Vec3, max: Vec3, material: u16) {
        let (x0, y0, z0) = (min.x, min.y, min.z);
        let (x1, y1, z1) = (max.x, max.y, max.z);
        let v = |x, y, z| Vec3::new(x, y, z);
        self.push_quad(v(x0, y0, z1), v(x1, y0, z1), v(x1, y1, z1), v(x0, y1, z1), material); // +z
        self.push_quad(v(x1, y0, z0), v(x0, y0, z0), v(x0, y1, z0), v(x1, y1, z0), material); // -z
        self.push_quad(v(x1, y0, z1), v(x1, y0, z0), v(x1, y1, z0), v(x1, y1, z1), material); // +x
        self.push_quad(v(x0, y0, z0), v(x0, y0, z1), v(x0, y1, z1), v(x0, y1, z0), material); // -x
        self.push_quad(v(x0, y1, z1), v(x1, y1, z1), v(x1, y1, z0), v(x0, y1, z0), material); // +y
        self.push_quad(v(x0, y0, z0), v(x1, y0, z0), v(x1, y0, z1), v(x0, y0, z1), material);
        // -y
    }

    /// Appends another mesh, remapping its materials into this table.
    pub fn append(&mut self, other: &TriangleMesh) {
        let remap: Vec<u16> = other.materials.iter().map(|m| self.add_material(m.clone())).collect();
        let base = self.positions.len() as u32;
        match (&mut self.vertex_colors, &other.vertex_colors) {
            (Some(mine), Some(theirs)) => mine.extend_from_slice(theirs),
            (Some(mine), None) => mine.extend(std::iter::repeat_n([1.0; 3], other.positions.len())),
            (None, Some(theirs)) if self.positions.is_empty() => self.vertex_colors = Some(theirs.clone()),
            (None, Some(theirs)) => {
                let mut colors = vec![[1.0; 3]; self.positions.len()];
                colors.extend_from_slice(theirs);
                self.vertex_colors = Some(colors);
            }
            (None, None) => {}
        }
        self.positions.extend_from_slice(&other.positions);
        self.triangles.extend(other.triangles.iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
        self.triangle_materials.extend(other.triangle_materials.iter().map(|&m| remap[m as usize]));
    }

    /// Rotates the mesh so that `up` becomes +y.
    pub fn apply_up_axis(&mut self, up: UpAxis) {
        if up == UpAxis::Z {
            // Rotation of −90° about x: (x, y, z) → (x, z, −y).
            for p in &mut self.positions {
                *p = Vec3::new(p.x, p.z, -p.y);
            }
        }
    }

    /// Checks the invariants every consumer relies on: at least one triangle, finite vertices,
    /// indices and material ids in range, matching per-vertex colour count.
    pub fn validate(&self) -> Result<()> {
        if self.triangles.is_empty() {
            return Err(Error::InvalidMesh("the mesh has no triangles".into()));
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(Error::InvalidMesh(format!("vertex {i} is not finite: {:?}", self.positions[i])));
        }
        let n = self.positions.len() as u32;
        if let Some((i, t)) = self.triangles.iter().enumerate().find(|(_, t)| t.iter().any(|&v| v >= n)) {
            return Err(Error::InvalidMesh(format!("triangle {i} indexes vertex {t:?} but there are {n} vertices")));
        }
        if self.triangle_materials.len() != self.triangles.len() {
            return Err(Error::InvalidMesh(format!(
                "{} material ids for {} triangles",
                self.triangle_materials.len(),
                self.triangles.len()
            )));
        }
        let m = self.materials.len();
        if let Some(i) = self.triangle_materials.iter().position(|&id| id as usize >= m) {
            return Err(Error::InvalidMesh(format!(
                "triangle {i} uses material {} of {m}",
                self.triangle_materials[i]
            )));
        }
        if let Some(colors) = &self.vertex_colors {
            if colors.len() != self.positions.len() {
                return Err(Error::InvalidMesh(format!("{} vertex colours for {} vertices", colors.len(), n)));
            }
        }
        Ok(())
    }

    /// Unit normal of triangle `t` (zero for a degenerate triangle).
    pub fn triangle_normal(&self, t: usize) -> Vec3 {
        let [a, b, c] = self.triangles[t].map(|i| self.positions[i as usize]);
        (b - a).cross(c - a).normalize_or_zero()
    }
}
