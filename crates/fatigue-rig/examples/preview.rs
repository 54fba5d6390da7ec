//! Render the procedural character front and side (orthographic, Lambert-shaded) into a
//! PGM image, to eyeball proportions: `cargo run -p fatigue-rig --example preview -- OUT.pgm [VERTICES] [female]`.
//! The right half shows the fitted organs (x-ray) over a dimmed body.

use fatigue_rig::geometry::for_each_triangle;
use fatigue_rig::organs::{build_anatomy, AnatomyOptions};
use fatigue_rig::procedural::{build, CharacterOptions, Sex};
use fatigue_rig::regions::{find_regions, RegionConfig};
use glam::Vec3;

fn main() -> std::io::Result<()> {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "preview.pgm".to_string());
    let vertices = args.next().and_then(|v| v.parse().ok()).unwrap_or(8_000);
    let female = args.next().is_some_and(|s| s == "female");
    let options = if female {
        CharacterOptions {
            vertices,
            sex: Sex::Female,
            height_m: 1.65,
            mass_kg: 62.0,
        }
    } else {
        CharacterOptions {
            vertices,
            ..CharacterOptions::default()
        }
    };
    let character = build(&options);
    let mesh = &character.meshes[0];
    let regions = find_regions(&character, &RegionConfig::default()).expect("regions");
    let anatomy =
        build_anatomy(mesh, &regions[0], &character, &AnatomyOptions::default()).expect("anatomy");
    let (size, views) = (600usize, 4usize);
    let mut image = vec![0u8; size * size * views];
    // (points, counts, indices, intensity, first view tile)
    type Layer = (Vec<glam::Vec3>, Vec<i32>, Vec<i32>, f32, usize);
    let mut layers: Vec<Layer> = vec![(
        mesh.points.clone(),
        mesh.face_vertex_counts.clone(),
        mesh.face_vertex_indices.clone(),
        1.0,
        0,
    )];
    for organ in &anatomy.organs {
        layers.push((
            organ.points.clone(),
            organ.face_vertex_counts.clone(),
            organ.face_vertex_indices.clone(),
            1.0,
            2,
        ));
    }
    layers.push((
        mesh.points.clone(),
        mesh.face_vertex_counts.clone(),
        mesh.face_vertex_indices.clone(),
        0.25,
        2,
    ));
    let mut depths = vec![vec![f32::MIN; size * size]; views];
    for (points, counts, indices, intensity, first_view) in &layers {
        for view in *first_view..*first_view + 2 {
            let tile = view;
            let view = view % 2;
            let depth = &mut depths[tile];
            // View 0 looks at the front (down -Z), view 1 at the left side (down -X).
            let project = |p: Vec3| {
                if view == 0 {
                    Vec3::new(p.x, p.y, p.z)
                } else {
                    Vec3::new(-p.z, p.y, p.x)
                }
            };
            let scale = size as f32 / 2.0;
            let to_pixel = |p: Vec3| {
                (
                    p.x * scale + size as f32 / 2.0,
                    size as f32 - p.y * scale - 20.0,
                )
            };
            for_each_triangle(points.len(), counts, indices, |a, b, c| {
                let (pa, pb, pc) = (project(points[a]), project(points[b]), project(points[c]));
                let normal = (pb - pa).cross(pc - pa).normalize_or_zero();
                if normal.z <= 0.0 {
                    return;
                }
                let shade = ((40.0
                    + 215.0 * normal.dot(Vec3::new(0.3, 0.4, 1.0).normalize()).max(0.0))
                    * intensity) as u8;
                let (ax, ay) = to_pixel(pa);
                let (bx, by) = to_pixel(pb);
                let (cx, cy) = to_pixel(pc);
                let area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
                if area.abs() < 1e-9 {
                    return;
                }
                let (x0, x1) = (
                    ax.min(bx).min(cx).max(0.0) as usize,
                    (ax.max(bx).max(cx) as usize).min(size - 1),
                );
                let (y0, y1) = (
                    ay.min(by).min(cy).max(0.0) as usize,
                    (ay.max(by).max(cy) as usize).min(size - 1),
                );
                for y in y0..=y1 {
                    for x in x0..=x1 {
                        let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                        let w0 = ((bx - px) * (cy - py) - (by - py) * (cx - px)) / area;
                        let w1 = ((cx - px) * (ay - py) - (cy - py) * (ax - px)) / area;
                        let w2 = 1.0 - w0 - w1;
                        if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                            continue;
                        }
                        let z = w0 * pa.z + w1 * pb.z + w2 * pc.z;
                        let i = y * size + x;
                        let pixel = &mut image[y * size * views + tile * size + x];
                        if *intensity < 1.0 {
                            // The dimmed body never hides the organs.
                            if *pixel == 0 {
                                *pixel = shade;
                            }
                        } else if z > depth[i] {
                            depth[i] = z;
                            *pixel = shade;
                        }
                    }
                }
            });
        }
    }
    let mut file = format!("P5\n{} {}\n255\n", size * views, size).into_bytes();
    file.extend(image);
    std::fs::write(out, file)
}
