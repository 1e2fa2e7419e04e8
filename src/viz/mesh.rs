//! Triangle meshes read from STL (ASCII or binary) and Wavefront OBJ files, as flat positions with a
//! normal per vertex (each triangle's own), ready to draw.

use crate::Error;
use std::path::Path;

/// A mesh: positions and normals, three floats per vertex, three vertices per triangle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// `x, y, z` of each vertex.
    pub positions: Vec<f32>,
    /// The unit normal at each vertex.
    pub normals: Vec<f32>,
}

impl Mesh {
    /// Reads an `.stl` or `.obj` file (by its extension).
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be read; [`Error::Scene`] naming the file when it is neither
    /// kind or holds no triangle.
    pub fn read(path: &Path) -> Result<Mesh, Error> {
        let bytes = std::fs::read(path).map_err(|e| Error::Io { reason: format!("{}: {e}", path.display()) })?;
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
        let tris = match ext.as_str() {
            "stl" => stl(&bytes),
            "obj" => obj(&String::from_utf8_lossy(&bytes)),
            _ => Err(format!("a mesh is an .stl or .obj file, not `{ext}`")),
        }
        .map_err(|problem| Error::Scene { problem: format!("{}: {problem}", path.display()) })?;
        if tris.is_empty() {
            return Err(Error::Scene { problem: format!("{}: no triangles", path.display()) });
        }
        Ok(Mesh::from_triangles(&tris))
    }

    /// A mesh from triangles, each triangle's normal from its winding.
    pub fn from_triangles(tris: &[[[f32; 3]; 3]]) -> Mesh {
        let mut m = Mesh::default();
        for t in tris {
            let u = [t[1][0] - t[0][0], t[1][1] - t[0][1], t[1][2] - t[0][2]];
            let v = [t[2][0] - t[0][0], t[2][1] - t[0][1], t[2][2] - t[0][2]];
            let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
            let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            let n = if l > 0.0 { [n[0] / l, n[1] / l, n[2] / l] } else { [0.0, 0.0, 1.0] };
            for p in t {
                m.positions.extend_from_slice(p);
                m.normals.extend_from_slice(&n);
            }
        }
        m
    }
}

fn stl(bytes: &[u8]) -> Result<Vec<[[f32; 3]; 3]>, String> {
    // Binary: an 80-byte header, a triangle count, and 50 bytes per triangle. ASCII files start with
    // "solid", but so do some binary ones: the length decides.
    if bytes.len() >= 84 {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if bytes.len() == 84 + 50 * count {
            let mut out = Vec::with_capacity(count);
            for k in 0..count {
                let base = 84 + 50 * k + 12;
                let f = |i: usize| {
                    let o = base + 4 * i;
                    f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]])
                };
                out.push([[f(0), f(1), f(2)], [f(3), f(4), f(5)], [f(6), f(7), f(8)]]);
            }
            return Ok(out);
        }
    }
    let text =
        std::str::from_utf8(bytes).map_err(|_| "neither a binary STL of the right length nor ASCII".to_string())?;
    let mut out = Vec::new();
    let mut tri: Vec<[f32; 3]> = Vec::with_capacity(3);
    for (no, line) in text.lines().enumerate() {
        let mut w = line.split_whitespace();
        if w.next() == Some("vertex") {
            let mut v = [0.0f32; 3];
            for c in &mut v {
                *c = w
                    .next()
                    .and_then(|s| s.parse().ok())
                    .ok_or_else(|| format!("line {}: a vertex needs three numbers", no + 1))?;
            }
            tri.push(v);
            if tri.len() == 3 {
                out.push([tri[0], tri[1], tri[2]]);
                tri.clear();
            }
        }
    }
    Ok(out)
}

fn obj(text: &str) -> Result<Vec<[[f32; 3]; 3]>, String> {
    let mut verts: Vec<[f32; 3]> = Vec::new();
    let mut out = Vec::new();
    for (no, line) in text.lines().enumerate() {
        let mut w = line.split_whitespace();
        match w.next() {
            Some("v") => {
                let mut v = [0.0f32; 3];
                for c in &mut v {
                    *c = w
                        .next()
                        .and_then(|s| s.parse().ok())
                        .ok_or_else(|| format!("line {}: a vertex needs three numbers", no + 1))?;
                }
                verts.push(v);
            }
            Some("f") => {
                // `f a b c ...` with `a`, `a/t`, `a/t/n` or `a//n`, 1-based or negative (from the end):
                // a polygon, fanned into triangles.
                let mut idx = Vec::new();
                for item in w {
                    let first = item.split('/').next().unwrap_or("");
                    let k: i64 = first.parse().map_err(|_| format!("line {}: face index `{item}`", no + 1))?;
                    let i = if k > 0 { k - 1 } else { verts.len() as i64 + k };
                    if i < 0 || i as usize >= verts.len() {
                        return Err(format!("line {}: face index {k} with {} vertices", no + 1, verts.len()));
                    }
                    idx.push(i as usize);
                }
                for j in 1..idx.len().saturating_sub(1) {
                    out.push([verts[idx[0]], verts[idx[j]], verts[idx[j + 1]]]);
                }
            }
            _ => {}
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_obj_quad_is_two_triangles_and_its_normals_follow_the_winding() {
        let m = obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
        assert_eq!(m.len(), 2);
        let mesh = Mesh::from_triangles(&m);
        assert_eq!(mesh.positions.len(), 18);
        assert!(mesh.normals.chunks(3).all(|n| n == [0.0, 0.0, 1.0]));
        assert!(obj("v 0 0 0\nf 1 2 3\n").is_err(), "an index past the vertices is refused");
    }

    #[test]
    fn ascii_and_binary_stl_read_the_same_triangle() {
        let ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let a = stl(ascii.as_bytes()).unwrap();
        let mut bin = vec![0u8; 80];
        bin.extend_from_slice(&1u32.to_le_bytes());
        for v in [0.0f32, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
            bin.extend_from_slice(&v.to_le_bytes());
        }
        bin.extend_from_slice(&[0, 0]);
        let b = stl(&bin).unwrap();
        assert_eq!(a, b);
        assert_eq!(a, vec![[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]]);
    }
}
