//! The `<visual>` elements of a URDF file, for `recording.rrd` (feature `rerun`): each
//! link's visual geometry with its origin in the link frame, and the material colour.
//!
//! Shown: `<box size>`, `<cylinder radius length>` (axis along the visual frame's z, as in
//! URDF), `<sphere radius>`, and `<mesh filename scale>` when the file is available — a path
//! relative to the URDF file's folder, `file://` followed by a path, or `package://PKG/…`
//! when the URDF file lies in a folder below one named PKG — in a format the Rerun Viewer
//! reads (`.stl`, `.obj`, `.glb`, `.gltf`). Not shown, each with the reason in
//! [`Visuals::skipped`]: other `package://` meshes (they need a ROS package path), missing
//! files and other mesh formats (e.g. COLLADA `.dae`). Colours: `<material><color rgba>` in the
//! visual, or a top-level `<material name>` it names; otherwise the viewer's default.
//!
//! Construction time only: this module allocates freely.

use mm_core::na::{UnitQuaternion, Vector3};
use std::path::{Path, PathBuf};

/// The geometry of one visual, in its visual frame (m).
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// A box centred on the visual origin; full edge lengths, m.
    Box {
        /// Edge lengths along x, y, z, m.
        size: [f64; 3],
    },
    /// A cylinder centred on the visual origin, its axis along z.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length along z, m.
        length: f64,
    },
    /// A sphere centred on the visual origin.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// A mesh file (available, of a format the viewer reads) with its scale per axis.
    Mesh {
        /// The resolved file path.
        path: PathBuf,
        /// Scale along x, y, z (URDF `scale`, default 1 1 1).
        scale: [f64; 3],
    },
}

/// One `<visual>` of a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Visual {
    /// The link it belongs to.
    pub link: String,
    /// Position of the visual origin in the link frame, m.
    pub xyz: Vector3<f64>,
    /// Orientation of the visual frame in the link frame (URDF `rpy`: R = Rz(y) Ry(p) Rx(r)).
    pub rotation: UnitQuaternion<f64>,
    /// The geometry.
    pub geometry: Geometry,
    /// RGBA colour (0-255), if the URDF gives one.
    pub rgba: Option<[u8; 4]>,
}

/// The visuals of a URDF file: those shown and those skipped (with the reason).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Visuals {
    /// Visuals that can be shown.
    pub shown: Vec<Visual>,
    /// `link: what (reason)` of each visual that cannot be shown.
    pub skipped: Vec<String>,
}

fn numbers<const N: usize>(text: &str, what: &str) -> Result<[f64; N], String> {
    let v: Vec<f64> = text
        .split_whitespace()
        .map(|s| {
            s.parse::<f64>()
                .map_err(|_| format!("{what}: {s:?} is not a number"))
        })
        .collect::<Result<_, _>>()?;
    let arr: [f64; N] = v
        .try_into()
        .map_err(|v: Vec<f64>| format!("{what}: expected {N} numbers, got {}", v.len()))?;
    if arr.iter().all(|x| x.is_finite()) {
        Ok(arr)
    } else {
        Err(format!("{what}: not finite"))
    }
}

fn attr_numbers<const N: usize>(
    node: roxmltree::Node<'_, '_>,
    name: &str,
    default: Option<[f64; N]>,
    what: &str,
) -> Result<[f64; N], String> {
    match node.attribute(name) {
        Some(t) => numbers(t, &format!("{what} {name}")),
        None => default.ok_or_else(|| format!("{what}: missing `{name}`")),
    }
}

fn rgba_of(node: roxmltree::Node<'_, '_>) -> Result<Option<[u8; 4]>, String> {
    let Some(c) = node.children().find(|n| n.has_tag_name("color")) else {
        return Ok(None);
    };
    let v: [f64; 4] = attr_numbers(c, "rgba", None, "material color")?;
    Ok(Some(v.map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8)))
}

/// The mesh formats the Rerun Viewer reads (by file extension, lower case).
const MESH_FORMATS: [&str; 4] = ["stl", "obj", "glb", "gltf"];

/// Parses the `<visual>` elements of the URDF `text`; `dir` is the URDF file's folder
/// (relative mesh paths are resolved against it).
///
/// # Errors
/// Malformed XML, or a malformed number of a visual (naming the link).
pub fn parse(text: &str, dir: &Path) -> Result<Visuals, String> {
    let doc = roxmltree::Document::parse(text).map_err(|e| format!("URDF: {e}"))?;
    let robot = doc.root_element();
    let mut materials = std::collections::HashMap::new();
    for m in robot.children().filter(|n| n.has_tag_name("material")) {
        if let (Some(name), Some(rgba)) = (m.attribute("name"), rgba_of(m)?) {
            materials.insert(name.to_string(), rgba);
        }
    }
    let mut out = Visuals::default();
    for link in robot.children().filter(|n| n.has_tag_name("link")) {
        let lname = link.attribute("name").unwrap_or("").to_string();
        for (i, vis) in link
            .children()
            .filter(|n| n.has_tag_name("visual"))
            .enumerate()
        {
            let what = format!("link {lname} visual {i}");
            let (xyz, rpy) = match vis.children().find(|n| n.has_tag_name("origin")) {
                Some(o) => (
                    attr_numbers(o, "xyz", Some([0.0; 3]), &what)?,
                    attr_numbers(o, "rpy", Some([0.0; 3]), &what)?,
                ),
                None => ([0.0; 3], [0.0; 3]),
            };
            let rgba = match vis.children().find(|n| n.has_tag_name("material")) {
                Some(m) => match rgba_of(m)? {
                    Some(c) => Some(c),
                    None => m.attribute("name").and_then(|n| materials.get(n).copied()),
                },
                None => None,
            };
            let Some(g) = vis
                .children()
                .find(|n| n.has_tag_name("geometry"))
                .and_then(|g| g.children().find(|n| n.is_element()))
            else {
                out.skipped.push(format!("{what}: no geometry"));
                continue;
            };
            let geometry = match g.tag_name().name() {
                "box" => Geometry::Box {
                    size: attr_numbers(g, "size", None, &what)?,
                },
                "cylinder" => Geometry::Cylinder {
                    radius: attr_numbers::<1>(g, "radius", None, &what)?[0],
                    length: attr_numbers::<1>(g, "length", None, &what)?[0],
                },
                "sphere" => Geometry::Sphere {
                    radius: attr_numbers::<1>(g, "radius", None, &what)?[0],
                },
                "mesh" => {
                    let file = g.attribute("filename").unwrap_or("");
                    let scale = attr_numbers(g, "scale", Some([1.0; 3]), &what)?;
                    match mesh_path(file, dir) {
                        Ok(path) => Geometry::Mesh { path, scale },
                        Err(reason) => {
                            out.skipped
                                .push(format!("{what}: mesh {file:?} ({reason})"));
                            continue;
                        }
                    }
                }
                other => {
                    out.skipped.push(format!(
                        "{what}: geometry <{other}> is not a URDF primitive"
                    ));
                    continue;
                }
            };
            out.shown.push(Visual {
                link: lname.clone(),
                xyz: Vector3::from(xyz),
                rotation: UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
                geometry,
                rgba,
            });
        }
    }
    Ok(out)
}

/// The file of a mesh `filename`, or why it cannot be shown.
fn mesh_path(filename: &str, dir: &Path) -> Result<PathBuf, String> {
    let path = if let Some(rest) = filename.strip_prefix("package://") {
        // `package://PKG/REST`: the URDF inside its package, in a folder below one named PKG.
        let (pkg, rest) = rest.split_once('/').unwrap_or((rest, ""));
        let root = dir
            .ancestors()
            .find(|a| a.file_name().is_some_and(|n| n == pkg))
            .ok_or_else(|| {
                format!("package {pkg:?} is not a folder above the URDF file (no ROS package path)")
            })?;
        root.join(rest)
    } else {
        let rel = filename.strip_prefix("file://").unwrap_or(filename);
        if rel.is_empty() {
            return Err("no filename".into());
        }
        dir.join(rel)
    };
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if !MESH_FORMATS.contains(&ext.as_str()) {
        return Err(format!(
            "format `.{ext}` is not one the viewer reads: {}",
            MESH_FORMATS.join(", ")
        ));
    }
    if !path.is_file() {
        return Err(format!("{} is not a file", path.display()));
    }
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = r#"<robot name="r">
      <material name="steel"><color rgba="0.5 0.5 0.5 1"/></material>
      <link name="base">
        <visual><origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966"/>
          <geometry><box size="0.8 0.6 0.2"/></geometry><material name="steel"/></visual>
        <visual><geometry><cylinder radius="0.05" length="0.3"/></geometry>
          <material name="red"><color rgba="1 0 0 0.5"/></material></visual>
      </link>
      <link name="tool"><visual><geometry><sphere radius="0.02"/></geometry></visual>
        <visual><geometry><mesh filename="package://ur/meshes/wrist.stl"/></geometry></visual>
        <visual><geometry><mesh filename="package://pkg/meshes/tool.stl"/></geometry></visual>
        <visual><geometry><mesh filename="meshes/wrist.dae"/></geometry></visual>
        <visual><geometry><mesh filename="meshes/tool.stl" scale="0.001 0.001 0.001"/></geometry></visual>
        <visual><geometry><mesh filename="meshes/missing.obj"/></geometry></visual>
      </link>
    </robot>"#;

    #[test]
    fn primitives_materials_and_available_meshes_are_shown_the_rest_skipped_with_a_reason() {
        // The package layout pkg/{urdf/robot.urdf, urdf/meshes/tool.stl, meshes/tool.stl}.
        let pkg = std::env::temp_dir()
            .join(format!("mm_urdf_visuals_{}", std::process::id()))
            .join("pkg");
        let dir = pkg.join("urdf");
        std::fs::create_dir_all(dir.join("meshes")).unwrap();
        std::fs::create_dir_all(pkg.join("meshes")).unwrap();
        std::fs::write(dir.join("meshes/tool.stl"), b"solid t\nendsolid t\n").unwrap();
        std::fs::write(dir.join("meshes/wrist.dae"), b"<COLLADA/>").unwrap();
        std::fs::write(pkg.join("meshes/tool.stl"), b"solid t\nendsolid t\n").unwrap();
        let v = parse(URDF, &dir).unwrap();
        assert_eq!(v.shown.len(), 5, "{v:?}");
        let b = &v.shown[0];
        assert_eq!(
            (b.link.as_str(), b.rgba),
            ("base", Some([128, 128, 128, 255]))
        );
        assert_eq!(
            b.geometry,
            Geometry::Box {
                size: [0.8, 0.6, 0.2]
            }
        );
        assert_eq!(b.xyz, Vector3::new(0.0, 0.0, 0.1));
        // rpy = (0, 0, π/2): the visual's x axis is the link's y axis.
        let x = b.rotation * Vector3::x();
        assert!((x - Vector3::y()).norm() < 1e-15, "{x}");
        assert_eq!(v.shown[1].rgba, Some([255, 0, 0, 128]));
        assert_eq!(
            v.shown[1].geometry,
            Geometry::Cylinder {
                radius: 0.05,
                length: 0.3
            }
        );
        assert_eq!(v.shown[2].geometry, Geometry::Sphere { radius: 0.02 });
        assert_eq!(
            v.shown[3].geometry,
            Geometry::Mesh {
                path: pkg.join("meshes/tool.stl"),
                scale: [1.0; 3]
            }
        );
        assert_eq!(
            v.shown[4].geometry,
            Geometry::Mesh {
                path: dir.join("meshes/tool.stl"),
                scale: [0.001; 3]
            }
        );
        assert_eq!(v.skipped.len(), 3, "{:?}", v.skipped);
        assert!(v.skipped[0].contains("package \"ur\""), "{}", v.skipped[0]);
        assert!(v.skipped[1].contains("`.dae`"), "{}", v.skipped[1]);
        assert!(v.skipped[2].contains("missing.obj") && v.skipped[2].contains("not a file"));
        let _ = std::fs::remove_dir_all(pkg.parent().unwrap());
    }

    #[test]
    fn malformed_numbers_name_the_link_and_visual() {
        let bad = r#"<robot name="r"><link name="l"><visual>
            <geometry><box size="1 x 2"/></geometry></visual></link></robot>"#;
        let e = parse(bad, Path::new(".")).unwrap_err();
        assert!(
            e.contains("link l visual 0") && e.contains("not a number"),
            "{e}"
        );
        let bad = r#"<robot name="r"><link name="l"><visual>
            <geometry><cylinder radius="1"/></geometry></visual></link></robot>"#;
        let e = parse(bad, Path::new(".")).unwrap_err();
        assert!(e.contains("missing `length`"), "{e}");
    }
}
