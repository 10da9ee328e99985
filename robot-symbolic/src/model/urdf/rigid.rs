//! f64 rigid-body math for the URDF import: rotations from roll, pitch and yaw (exact at
//! quarter turns) and back, rigid transforms, and bodies (mass, centre of mass, inertia)
//! moved between frames and combined.

/// A 3x3 matrix, rows first.
pub(crate) type Mat3 = [[f64; 3]; 3];
/// A 3-vector.
pub(crate) type Vec3 = [f64; 3];

/// The identity matrix.
pub(crate) const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Cosine and sine of an angle; exactly 0 and +-1 at a multiple `quarter` of pi/2, and at 0.
pub(crate) fn cos_sin(value: f64, quarter: Option<i64>) -> (f64, f64) {
    match quarter.map(|k| k.rem_euclid(4)) {
        Some(0) => (1.0, 0.0),
        Some(1) => (0.0, 1.0),
        Some(2) => (-1.0, 0.0),
        Some(_) => (0.0, -1.0),
        None if value == 0.0 => (1.0, 0.0),
        None => (value.cos(), value.sin()),
    }
}

/// The elementary rotation about coordinate axis `axis` (0 = x, 1 = y, 2 = z) with this
/// cosine and sine.
fn turn(axis: usize, (c, s): (f64, f64)) -> Mat3 {
    let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut m = [[0.0; 3]; 3];
    m[axis][axis] = 1.0;
    m[i][i] = c;
    m[j][j] = c;
    m[i][j] = -s;
    m[j][i] = s;
    m
}

/// `Rz(yaw) Ry(pitch) Rx(roll)` from the cosines and sines of roll, pitch and yaw.
pub(crate) fn rpy_matrix(cs: [(f64, f64); 3]) -> Mat3 {
    mul(&turn(2, cs[2]), &mul(&turn(1, cs[1]), &turn(0, cs[0])))
}

/// Roll, pitch and yaw of a rotation matrix (`R = Rz(yaw) Ry(pitch) Rx(roll)`), pitch in
/// [-pi/2, pi/2]; at pitch = +-pi/2 (gimbal lock) yaw is taken as 0.
pub(crate) fn matrix_rpy(r: &Mat3) -> Vec3 {
    let cp = r[0][0].hypot(r[1][0]);
    let pitch = (-r[2][0]).atan2(cp);
    if cp < 1e-12 {
        // R = [[0, sp sr, sp cr], [0, cr, -sr], [-sp, 0, 0]] with yaw = 0.
        let roll = (-r[1][2]).atan2(r[1][1]);
        [roll, pitch, 0.0]
    } else {
        [r[2][1].atan2(r[2][2]), pitch, r[1][0].atan2(r[0][0])]
    }
}

/// The matrix product `a b`.
pub(crate) fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    out
}

/// The product `a v`.
pub(crate) fn mul_vec(a: &Mat3, v: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

/// `r i r^T`: a tensor given in a frame rotated by `r`, in the outer frame.
pub(crate) fn rotate_tensor(r: &Mat3, i: &Mat3) -> Mat3 {
    let ri = mul(r, i);
    let mut out = [[0.0; 3]; 3];
    for (a, row) in out.iter_mut().enumerate() {
        for (b, cell) in row.iter_mut().enumerate() {
            *cell = ri[a][0] * r[b][0] + ri[a][1] * r[b][1] + ri[a][2] * r[b][2];
        }
    }
    out
}

/// A rigid transform: a frame's rotation and origin in an outer frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Iso {
    /// The frame's axes in the outer frame (columns).
    pub rot: Mat3,
    /// The frame's origin in the outer frame.
    pub pos: Vec3,
}

impl Iso {
    /// The identity transform.
    pub(crate) const IDENTITY: Iso = Iso {
        rot: IDENTITY,
        pos: [0.0; 3],
    };

    /// `self * inner`: `inner`'s frame (given in `self`'s frame) in the outer frame.
    pub(crate) fn then(&self, inner: &Iso) -> Iso {
        let moved = mul_vec(&self.rot, &inner.pos);
        Iso {
            rot: mul(&self.rot, &inner.rot),
            pos: [0, 1, 2].map(|k| self.pos[k] + moved[k]),
        }
    }
}

/// A rigid body: mass, centre of mass and rotational inertia about the centre of mass, both
/// in one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Body {
    /// Mass.
    pub mass: f64,
    /// Centre of mass.
    pub com: Vec3,
    /// Inertia tensor about the centre of mass, in the frame's axes.
    pub inertia: Mat3,
}

impl Body {
    /// The body given in the frame `at` (relative to the outer frame), in the outer frame.
    pub(crate) fn moved(&self, at: &Iso) -> Body {
        let c = mul_vec(&at.rot, &self.com);
        Body {
            mass: self.mass,
            com: [0, 1, 2].map(|k| at.pos[k] + c[k]),
            inertia: rotate_tensor(&at.rot, &self.inertia),
        }
    }

    /// Whether the body carries nothing (zero mass and zero inertia).
    pub(crate) fn is_empty(&self) -> bool {
        self.mass == 0.0 && self.inertia.iter().flatten().all(|x| *x == 0.0)
    }
}

/// The bodies rigidly joined (all in one frame): the mass sum, the combined centre of mass
/// and the inertia about it (parallel-axis theorem). Massless bodies add only their
/// rotational inertia; with no mass at all, the centre of mass is the origin.
pub(crate) fn combine(bodies: &[Body]) -> Body {
    let mass: f64 = bodies.iter().map(|b| b.mass).sum();
    let mut com = [0.0; 3];
    if mass > 0.0 {
        for b in bodies {
            for (k, c) in com.iter_mut().enumerate() {
                *c += b.mass * b.com[k];
            }
        }
        com = com.map(|c| c / mass);
    }
    let mut inertia = [[0.0; 3]; 3];
    for b in bodies {
        let d = [0, 1, 2].map(|k| b.com[k] - com[k]);
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for (r, row) in inertia.iter_mut().enumerate() {
            for (c, cell) in row.iter_mut().enumerate() {
                let delta = if r == c { 1.0 } else { 0.0 };
                *cell += b.inertia[r][c] + b.mass * (d2 * delta - d[r] * d[c]);
            }
        }
    }
    Body { mass, com, inertia }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Mat3, b: &Mat3) -> bool {
        a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .all(|(x, y)| (x - y).abs() < 1e-12)
    }

    fn matrix(rpy: Vec3) -> Mat3 {
        rpy_matrix(rpy.map(|a| cos_sin(a, None)))
    }

    #[test]
    fn rpy_round_trips() {
        for rpy in [
            [0.3, -0.2, 0.5],
            [0.0, 0.0, 0.0],
            [-2.0, 1.2, 3.0],
            [0.4, std::f64::consts::FRAC_PI_2, 0.0],
            [0.4, -std::f64::consts::FRAC_PI_2, 0.0],
        ] {
            let r = matrix(rpy);
            assert!(close(&matrix(matrix_rpy(&r)), &r), "{rpy:?}");
        }
    }

    #[test]
    fn quarter_turns_are_exact() {
        let r = rpy_matrix([
            cos_sin(0.0, None),
            cos_sin(0.0, None),
            cos_sin(0.0, Some(1)),
        ]);
        assert_eq!(r, [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
        assert_eq!(cos_sin(0.0, Some(-1)), (0.0, -1.0));
        assert_eq!(cos_sin(0.0, Some(6)), (-1.0, 0.0));
    }

    #[test]
    fn two_point_masses() {
        let a = Body {
            mass: 1.0,
            com: [0.0, 0.0, 0.0],
            inertia: [[0.0; 3]; 3],
        };
        let b = Body {
            com: [2.0, 0.0, 0.0],
            ..a
        };
        let c = combine(&[a, b]);
        assert_eq!(c.mass, 2.0);
        assert_eq!(c.com, [1.0, 0.0, 0.0]);
        // Two unit masses at distance 1 from the axis: 2 about y and z, 0 about x.
        assert_eq!(
            c.inertia,
            [[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]]
        );
    }
}
