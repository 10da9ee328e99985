//! The oracle's 3D and spatial (6D) algebra: vectors, poses, Plücker transforms, spatial
//! inertias.

/// A 3-vector.
pub type V3 = [f64; 3];
/// A 3x3 matrix, row-major (`m[row][col]`).
pub type M3 = [[f64; 3]; 3];
/// A spatial (6D) vector, motion `[omega; v]` or force `[n; f]`.
pub type V6 = [f64; 6];
/// A 6x6 matrix, row-major.
pub type M6 = [[f64; 6]; 6];

// ---------------------------------------------------------------------------------------
// 3D helpers
// ---------------------------------------------------------------------------------------

pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn dot3(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn add3(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub fn sub3(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn scale3(s: f64, a: V3) -> V3 {
    [s * a[0], s * a[1], s * a[2]]
}

pub fn mv3(m: &M3, v: V3) -> V3 {
    [dot3(m[0], v), dot3(m[1], v), dot3(m[2], v)]
}

/// m^T v.
pub fn mtv3(m: &M3, v: V3) -> V3 {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}

pub fn mm3(a: &M3, b: &M3) -> M3 {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

pub fn transpose3(a: &M3) -> M3 {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = a[j][i];
        }
    }
    out
}

/// The cross-product matrix: skew(a) b = a x b.
pub fn skew(a: V3) -> M3 {
    [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]]
}

pub const IDENTITY3: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

// ---------------------------------------------------------------------------------------
// Homogeneous poses
// ---------------------------------------------------------------------------------------

/// The pose of a frame B in a frame A: `rot` has B's axes as columns in A coordinates,
/// `pos` is B's origin in A coordinates. A point p_B maps to `rot p_B + pos`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Orientation (columns: B's axes in A).
    pub rot: M3,
    /// Origin of B in A.
    pub pos: V3,
}

impl Pose {
    /// The identity pose.
    pub const IDENTITY: Pose = Pose {
        rot: IDENTITY3,
        pos: [0.0; 3],
    };

    pub fn rot_x(angle: f64) -> Pose {
        let (s, c) = angle.sin_cos();
        Pose {
            rot: [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
            pos: [0.0; 3],
        }
    }

    pub fn rot_z(angle: f64) -> Pose {
        let (s, c) = angle.sin_cos();
        Pose {
            rot: [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
            pos: [0.0; 3],
        }
    }

    /// Roll-pitch-yaw as URDF reads it: `Rz(yaw) Ry(pitch) Rx(roll)`.
    pub fn rpy(rpy: V3) -> Pose {
        let (sy, cy) = rpy[1].sin_cos();
        let ry = Pose {
            rot: [[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]],
            pos: [0.0; 3],
        };
        Pose::rot_z(rpy[2]).then(&ry).then(&Pose::rot_x(rpy[0]))
    }

    /// Rodrigues: a turn by `angle` about the unit `axis`.
    pub fn axis_angle(axis: V3, angle: f64) -> Pose {
        let (s, c) = angle.sin_cos();
        let k = skew(axis);
        let kk = mm3(&k, &k);
        Pose {
            rot: std::array::from_fn(|r| {
                std::array::from_fn(|col| {
                    IDENTITY3[r][col] + s * k[r][col] + (1.0 - c) * kk[r][col]
                })
            }),
            pos: [0.0; 3],
        }
    }

    pub fn trans(pos: V3) -> Pose {
        Pose {
            rot: IDENTITY3,
            pos,
        }
    }

    /// `self * other`: the pose of C in A from that of B in A (self) and C in B (other).
    pub fn then(&self, other: &Pose) -> Pose {
        Pose {
            rot: mm3(&self.rot, &other.rot),
            pos: add3(mv3(&self.rot, other.pos), self.pos),
        }
    }

    /// A point given in B, in A coordinates.
    pub fn point(&self, p: V3) -> V3 {
        add3(mv3(&self.rot, p), self.pos)
    }

    /// The Plücker motion transform from A coordinates to B coordinates, ^B X_A.
    pub fn to_plucker(self) -> Xform {
        Xform {
            e: transpose3(&self.rot),
            r: self.pos,
        }
    }
}

// ---------------------------------------------------------------------------------------
// Spatial algebra
// ---------------------------------------------------------------------------------------

pub fn sv(w: V3, v: V3) -> V6 {
    [w[0], w[1], w[2], v[0], v[1], v[2]]
}

pub fn top(a: &V6) -> V3 {
    [a[0], a[1], a[2]]
}

pub fn bottom(a: &V6) -> V3 {
    [a[3], a[4], a[5]]
}

/// Dot product of two 6-vectors (a motion and a force vector: power).
pub fn dot6(a: &V6, b: &V6) -> f64 {
    (0..6).map(|k| a[k] * b[k]).sum()
}

pub fn add6(a: &V6, b: &V6) -> V6 {
    std::array::from_fn(|k| a[k] + b[k])
}

pub fn scale6(s: f64, a: &V6) -> V6 {
    std::array::from_fn(|k| s * a[k])
}

/// Motion cross product v x m.
pub fn crm(v: &V6, m: &V6) -> V6 {
    let (w, vo) = (top(v), bottom(v));
    let (mw, mv) = (top(m), bottom(m));
    sv(cross(w, mw), add3(cross(w, mv), cross(vo, mw)))
}

/// Force cross product v x* f.
pub fn crf(v: &V6, f: &V6) -> V6 {
    let (w, vo) = (top(v), bottom(v));
    let (n, fo) = (top(f), bottom(f));
    sv(add3(cross(w, n), cross(vo, fo)), cross(w, fo))
}

pub fn mat6_vec(m: &M6, v: &V6) -> V6 {
    std::array::from_fn(|r| dot6(&m[r], v))
}

pub fn mat6_mul(a: &M6, b: &M6) -> M6 {
    let mut out = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            out[i][j] = (0..6).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

pub fn transpose6(a: &M6) -> M6 {
    let mut out = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            out[i][j] = a[j][i];
        }
    }
    out
}

pub fn add_mat6(a: &M6, b: &M6) -> M6 {
    let mut out = *a;
    for i in 0..6 {
        for j in 0..6 {
            out[i][j] += b[i][j];
        }
    }
    out
}

/// A Plücker transform ^B X_A from A coordinates to B coordinates: `e` rotates A
/// coordinates into B coordinates, `r` is B's origin relative to A's, in A coordinates.
/// As a matrix (on motion vectors): `[E 0; -E rx E]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Xform {
    /// Rotation from A coordinates to B coordinates.
    pub e: M3,
    /// B's origin in A coordinates.
    pub r: V3,
}

impl Xform {
    /// The identity transform.
    pub const IDENTITY: Xform = Xform {
        e: IDENTITY3,
        r: [0.0; 3],
    };

    /// ^B X_A m: a motion vector from A to B coordinates.
    pub fn motion(&self, m: &V6) -> V6 {
        let w = top(m);
        let v = bottom(m);
        sv(mv3(&self.e, w), mv3(&self.e, sub3(v, cross(self.r, w))))
    }

    /// ^B X*_A f: a force vector from A to B coordinates.
    pub fn force(&self, f: &V6) -> V6 {
        let n = top(f);
        let fo = bottom(f);
        sv(mv3(&self.e, sub3(n, cross(self.r, fo))), mv3(&self.e, fo))
    }

    /// (^B X_A)^-1 m = ^A X_B m: a motion vector from B back to A coordinates.
    pub fn inv_motion(&self, m: &V6) -> V6 {
        let w = mtv3(&self.e, top(m));
        let v = add3(mtv3(&self.e, bottom(m)), cross(self.r, w));
        sv(w, v)
    }

    /// (^B X_A)^T f = ^A X*_B f: a force vector from B back to A coordinates.
    pub fn transpose_force(&self, f: &V6) -> V6 {
        let fo = mtv3(&self.e, bottom(f));
        let n = add3(mtv3(&self.e, top(f)), cross(self.r, fo));
        sv(n, fo)
    }

    /// `self * inner` = ^C X_A from self = ^C X_B and inner = ^B X_A.
    pub fn after(&self, inner: &Xform) -> Xform {
        Xform {
            e: mm3(&self.e, &inner.e),
            r: add3(inner.r, mtv3(&inner.e, self.r)),
        }
    }

    /// The 6x6 matrix acting on motion vectors.
    pub fn matrix(&self) -> M6 {
        let mut out = [[0.0; 6]; 6];
        let erx = mm3(&self.e, &skew(self.r));
        for i in 0..3 {
            for j in 0..3 {
                out[i][j] = self.e[i][j];
                out[3 + i][3 + j] = self.e[i][j];
                out[3 + i][j] = -erx[i][j];
            }
        }
        out
    }
}

/// X^T I X: an inertia given in B coordinates (`inertia`), in A coordinates, X = ^B X_A.
pub fn inertia_to_parent(x: &Xform, inertia: &M6) -> M6 {
    let xm = x.matrix();
    mat6_mul(&transpose6(&xm), &mat6_mul(inertia, &xm))
}

/// The spatial inertia about the frame origin of a body with mass `m`, centre of mass `c`
/// and rotational inertia `ic` about the centre of mass (all in the frame's coordinates):
/// `[Ic + m cx cx^T, m cx; m cx^T, m 1]`.
pub fn spatial_inertia(m: f64, c: V3, ic: &M3) -> M6 {
    let cx = skew(c);
    let cxcxt = mm3(&cx, &transpose3(&cx));
    let mut out = [[0.0; 6]; 6];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = ic[i][j] + m * cxcxt[i][j];
            out[i][3 + j] = m * cx[i][j];
            out[3 + i][j] = m * cx[j][i];
        }
        out[3 + i][3 + i] = m;
    }
    out
}
