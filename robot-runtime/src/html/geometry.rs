//! Where the joints sit (DH rows or general frames, in numbers) and the forward kinematics
//! of their origins and axes.

use nalgebra::{Matrix4, Vector3};

/// Where a joint sits on the previous link frame, in numbers (as in the model files).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mount {
    /// Spong's DH row: T(i-1, i) = Rz(theta) Tz(d) Tx(a) Rx(alpha); joint i turns about
    /// z_{i-1}.
    Standard {
        /// Link length, m.
        a: f64,
        /// Link twist, rad.
        alpha: f64,
        /// Link offset, m.
        d: f64,
        /// Joint angle offset, rad.
        theta: f64,
    },
    /// Craig's DH row: T(i-1, i) = Rx(alpha) Tx(a) Rz(theta) Tz(d); joint i turns about z_i.
    Modified {
        /// Link length, m.
        a: f64,
        /// Link twist, rad.
        alpha: f64,
        /// Link offset, m.
        d: f64,
        /// Joint angle offset, rad.
        theta: f64,
    },
    /// A general frame: T(xyz) Rz(yaw) Ry(pitch) Rx(roll), then the joint about or along
    /// the unit `axis` of that frame, through its origin.
    Frame {
        /// Origin, m.
        xyz: [f64; 3],
        /// Roll, pitch, yaw, rad.
        rpy: [f64; 3],
        /// Unit axis.
        axis: [f64; 3],
    },
}

/// One joint's placement with numbers: the joint variable is added to `theta` (revolute)
/// or `d` (prismatic) of a DH row, or turns/slides a frame about/along its axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRow {
    /// Where the joint sits.
    pub mount: Mount,
    /// Whether the joint is prismatic.
    pub prismatic: bool,
}

/// Index (into base, o_1, ..., o_N) of the point each joint's axis passes through: in
/// standard DH joint i moves about z_{i-1} through o_{i-1}, in modified DH and general
/// frames about an axis through o_i.
pub fn axis_points(rows: &[JointRow]) -> Vec<usize> {
    rows.iter()
        .enumerate()
        .map(|(j, row)| match row.mount {
            Mount::Standard { .. } => j,
            Mount::Modified { .. } | Mount::Frame { .. } => j + 1,
        })
        .collect()
}

/// Forward kinematics of the joints at `q`: the origin of every link frame 1..=N and
/// every joint's axis direction (unit z of frame i-1 in standard DH, of frame i in
/// modified DH, the frame's axis otherwise), in the base frame.
pub fn joint_axes(rows: &[JointRow], q: &[f64]) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let rot = |axis: Vector3<f64>, t: f64| {
        Matrix4::from(nalgebra::Rotation3::from_axis_angle(
            &nalgebra::Unit::new_normalize(axis),
            t,
        ))
    };
    let rz = |t: f64| rot(Vector3::z(), t);
    let rx = |t: f64| rot(Vector3::x(), t);
    let ry = |t: f64| rot(Vector3::y(), t);
    let shift = |v: Vector3<f64>| Matrix4::new_translation(&v);
    let tz = |d: f64| shift(Vector3::new(0.0, 0.0, d));
    let tx = |a: f64| shift(Vector3::new(a, 0.0, 0.0));
    let col = |t: &Matrix4<f64>, u: [f64; 3]| {
        let v = t.fixed_view::<3, 3>(0, 0) * Vector3::from(u);
        [v.x, v.y, v.z]
    };
    let mut t = Matrix4::<f64>::identity();
    let mut origins = Vec::with_capacity(rows.len());
    let mut axes = Vec::with_capacity(rows.len());
    for (row, &qi) in rows.iter().zip(q) {
        let moved = |theta: f64, d: f64| {
            if row.prismatic {
                (theta, d + qi)
            } else {
                (theta + qi, d)
            }
        };
        match row.mount {
            Mount::Standard { a, alpha, d, theta } => {
                let (theta, d) = moved(theta, d);
                axes.push(col(&t, [0.0, 0.0, 1.0]));
                t = t * rz(theta) * tz(d) * tx(a) * rx(alpha);
            }
            Mount::Modified { a, alpha, d, theta } => {
                let (theta, d) = moved(theta, d);
                t = t * rx(alpha) * tx(a) * rz(theta) * tz(d);
                axes.push(col(&t, [0.0, 0.0, 1.0]));
            }
            Mount::Frame { xyz, rpy, axis } => {
                t = t * shift(Vector3::from(xyz)) * rz(rpy[2]) * ry(rpy[1]) * rx(rpy[0]);
                let u = Vector3::from(axis);
                t *= if row.prismatic {
                    shift(u * qi)
                } else {
                    rot(u, qi)
                };
                axes.push(col(&t, axis));
            }
        }
        origins.push([t[(0, 3)], t[(1, 3)], t[(2, 3)]]);
    }
    (origins, axes)
}
