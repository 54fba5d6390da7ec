//! The rotation that best turns one set of directions onto another (rest-pose compensation).

use glam::{DQuat, DVec3};

/// Rotation R minimising sum |R from_i - to_i|^2 over unit directions. One direction gives the
/// shortest arc (twist about it is free); two or more non-parallel ones fix the rotation fully,
/// solved by Horn's quaternion method (Horn 1987, J. Opt. Soc. Am. A 4(4), "Closed-form solution
/// of absolute orientation using unit quaternions"). Zero-length inputs are ignored.
pub fn best_rotation(pairs: &[(DVec3, DVec3)]) -> DQuat {
    let pairs: Vec<(DVec3, DVec3)> = pairs
        .iter()
        .filter_map(|(from, to)| Some((from.try_normalize()?, to.try_normalize()?)))
        .collect();
    let Some(&(first_from, first_to)) = pairs.first() else {
        return DQuat::IDENTITY;
    };
    let all_parallel = pairs
        .iter()
        .all(|(from, _)| from.cross(first_from).length() < 1e-6);
    if all_parallel {
        return DQuat::from_rotation_arc(first_from, first_to);
    }
    // Horn's N matrix from the correlation S_ab = sum from_a * to_b; the eigenvector of its
    // largest eigenvalue is the optimal quaternion (w, x, y, z).
    let mut s = [[0.0f64; 3]; 3];
    for (from, to) in &pairs {
        let (f, t) = (from.to_array(), to.to_array());
        for a in 0..3 {
            for b in 0..3 {
                s[a][b] += f[a] * t[b];
            }
        }
    }
    let [[sxx, sxy, sxz], [syx, syy, syz], [szx, szy, szz]] = s;
    let n = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    let (values, vectors) = jacobi_eigen(n);
    let best = (0..4)
        .max_by(|&a, &b| values[a].total_cmp(&values[b]))
        .unwrap_or(0);
    let q = DQuat::from_xyzw(
        vectors[1][best],
        vectors[2][best],
        vectors[3][best],
        vectors[0][best],
    );
    q.normalize()
}

/// Eigen decomposition of a symmetric 4x4 matrix by cyclic Jacobi rotations; returns the
/// eigenvalues and the eigenvectors as columns.
#[allow(clippy::needless_range_loop)] // index notation mirrors the textbook update
fn jacobi_eigen(mut a: [[f64; 4]; 4]) -> ([f64; 4], [[f64; 4]; 4]) {
    let mut v = [[0.0; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _sweep in 0..50 {
        let off: f64 = (0..4)
            .flat_map(|p| (0..4).filter(move |&q| q != p).map(move |q| (p, q)))
            .map(|(p, q)| a[p][q] * a[p][q])
            .sum();
        if off < 1e-24 {
            break;
        }
        for p in 0..3 {
            for q in p + 1..4 {
                if a[p][q].abs() < 1e-300 {
                    continue;
                }
                // Rotation angle that zeroes a[p][q] (Golub & Van Loan, Matrix Computations, 8.5).
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for row in a.iter_mut() {
                    let (akp, akq) = (row[p], row[q]);
                    row[p] = c * akp - s * akq;
                    row[q] = s * akp + c * akq;
                }
                for k in 0..4 {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    ([a[0][0], a[1][1], a[2][2], a[3][3]], v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_known_rotation_from_three_directions() {
        let truth = DQuat::from_euler(glam::EulerRot::ZYX, 0.7, -0.4, 1.9);
        let from = [
            DVec3::new(0.1, 1.0, 0.0),
            DVec3::new(1.0, -1.0, 0.3),
            DVec3::new(-1.0, -1.0, 0.2),
        ];
        let pairs: Vec<_> = from.iter().map(|&f| (f, truth * f)).collect();
        let found = best_rotation(&pairs);
        assert!(
            found.dot(truth).abs() > 1.0 - 1e-9,
            "found {found:?}, truth {truth:?}"
        );
    }

    #[test]
    fn one_direction_gives_the_shortest_arc() {
        let found = best_rotation(&[(DVec3::X, DVec3::Y * 2.0)]);
        assert!((found * DVec3::X - DVec3::Y).length() < 1e-12);
        assert!(
            (found * DVec3::Z - DVec3::Z).length() < 1e-12,
            "no twist about the free axis"
        );
    }

    #[test]
    fn nothing_to_align_is_identity() {
        assert_eq!(best_rotation(&[(DVec3::ZERO, DVec3::X)]), DQuat::IDENTITY);
    }
}
