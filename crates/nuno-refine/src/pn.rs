//! PN triangles (Vlachos, Peters, Boyd, Mitchell 2001): a cubic Bézier patch per coarse
//! triangle from its corner positions and normals, with a quadratic normal field.

use nuno_mesh::Vec3;

use crate::{RefineError, Tessellation};

/// The PN surface of one frame: base points `P_smoothed` and unit control directions
/// `n_i` (eq. 2) per detail vertex, plus per-patch control points.
#[derive(Clone, Debug, Default)]
pub struct PnSurface {
    /// `P_smoothed` per detail vertex (m).
    pub positions: Vec<Vec3>,
    /// Unit PN normal per detail vertex (the control direction `n_i`).
    pub normals: Vec<Vec3>,
    control: Vec<[Vec3; 10]>,
    normal_control: Vec<[Vec3; 6]>,
}

impl PnSurface {
    /// This frame's cubic control points per coarse triangle (see [`pn_patch_point`]).
    pub fn control(&self) -> &[[Vec3; 10]] {
        &self.control
    }

    /// This frame's quadratic normal coefficients per coarse triangle.
    pub fn normal_control(&self) -> &[[Vec3; 6]] {
        &self.normal_control
    }
}

/// The ten cubic control points of the PN patch over corners `p` with normals `nrm`, in
/// the order b300, b030, b003, b210, b120, b201, b021, b102, b012, b111; and the six
/// quadratic normal coefficients n200, n020, n002, n110, n011, n101.
pub fn pn_patch_point(p: [Vec3; 3], nrm: [Vec3; 3]) -> ([Vec3; 10], [Vec3; 6]) {
    let [p1, p2, p3] = p;
    let [n1, n2, n3] = nrm;
    // Tangent-plane projection of the 1/3 point of edge i -> j onto corner i's plane.
    let b = |pi: Vec3, pj: Vec3, ni: Vec3| (2.0 * pi + pj - (pj - pi).dot(&ni) * ni) / 3.0;
    let b210 = b(p1, p2, n1);
    let b120 = b(p2, p1, n2);
    let b021 = b(p2, p3, n2);
    let b012 = b(p3, p2, n3);
    let b102 = b(p3, p1, n3);
    let b201 = b(p1, p3, n1);
    let e = (b210 + b120 + b021 + b012 + b102 + b201) / 6.0;
    let v = (p1 + p2 + p3) / 3.0;
    let b111 = e + (e - v) / 2.0;
    // Mid-edge normal: the average normal reflected across the plane perpendicular to
    // the edge, so an inflection along the edge is represented.
    let h = |pi: Vec3, pj: Vec3, ni: Vec3, nj: Vec3| {
        let d = pj - pi;
        let dd = d.norm_squared();
        let s = if dd > 0.0 { 2.0 * d.dot(&(ni + nj)) / dd } else { 0.0 };
        let m = ni + nj - s * d;
        m.try_normalize(1e-20).or_else(|| (ni + nj).try_normalize(1e-20)).unwrap_or(ni)
    };
    (
        [p1, p2, p3, b210, b120, b201, b021, b102, b012, b111],
        [n1, n2, n3, h(p1, p2, n1, n2), h(p2, p3, n2, n3), h(p3, p1, n3, n1)],
    )
}

impl Tessellation {
    /// Evaluates the PN surface for coarse positions `x` and unit coarse normals `nrm`
    /// (e.g. from [`Tessellation::coarse_normals`]). Allocation-free once `out` has been
    /// used with this tessellation.
    pub fn evaluate(&self, x: &[Vec3], nrm: &[Vec3], out: &mut PnSurface) -> Result<(), RefineError> {
        let _span = tracing::trace_span!("pn_triangles").entered();
        for (what, buf) in [("coarse positions", x), ("coarse normals", nrm)] {
            if buf.len() != self.n_coarse() {
                return Err(RefineError::Length { what, got: buf.len(), expected: self.n_coarse() });
            }
            if let Some(index) = buf.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
                return Err(RefineError::NotFinite { what, index });
            }
        }
        let n_tris = self.triangles().len();
        out.control.resize(n_tris, [Vec3::zeros(); 10]);
        out.normal_control.resize(n_tris, [Vec3::zeros(); 6]);
        for (t, tri) in self.triangles().iter().enumerate() {
            let (c, nc) = pn_patch_point(tri.map(|i| x[i as usize]), tri.map(|i| nrm[i as usize]));
            out.control[t] = c;
            out.normal_control[t] = nc;
        }
        let n_detail = self.n_detail();
        out.positions.resize(n_detail, Vec3::zeros());
        out.normals.resize(n_detail, Vec3::zeros());
        for d in 0..n_detail {
            let (t, l) = self.owner(d);
            if t == u32::MAX {
                // An isolated coarse vertex: no patch, the point itself.
                out.positions[d] = x[d];
                out.normals[d] = nrm[d];
                continue;
            }
            let (c, nc) = (&out.control[t as usize], &out.normal_control[t as usize]);
            let w = self.cubic(l as usize);
            let mut p = Vec3::zeros();
            for k in 0..10 {
                p += w[k] * c[k];
            }
            let q = self.quadratic(l as usize);
            let mut m = Vec3::zeros();
            for k in 0..6 {
                m += q[k] * nc[k];
            }
            out.positions[d] = p;
            out.normals[d] = m.try_normalize(1e-20).unwrap_or(nc[0]);
        }
        // The patch passes through the corners: keep coarse points bit-exact.
        out.positions[..self.n_coarse()].copy_from_slice(x);
        Ok(())
    }
}
