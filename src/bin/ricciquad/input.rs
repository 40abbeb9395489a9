//! Options every subcommand shares: the mesh file, its format and the feature options.

use crate::args::Args;
use ricciquad::features::{detect_features, parse_feature_edges, FeatureOptions, Features};
use ricciquad::input::{InputLimits, LoadOptions};
use ricciquad::io::Format;
use ricciquad::mesh::SurfaceMesh;
use ricciquad::repair::{weld_tolerance, RepairOptions, RepairReport, WeldReport};
use ricciquad::Error;

/// Option names handled by [`load`].
pub const INPUT_OPTIONS: &[&str] = &["format", "feature-angle", "features", "replace-features", "min-curve-edges", "repair", "max-faces", "max-vertices", "weld-tolerance"];
/// Switches (options without a value) among [`INPUT_OPTIONS`].
pub const INPUT_SWITCHES: &[&str] = &["replace-features", "repair"];

/// The loaded mesh and its features.
pub struct Input {
    pub mesh: SurfaceMesh,
    pub features: Features,
    /// What the weld (`--weld-tolerance`) merged and dropped.
    pub weld: WeldReport,
    /// What `--repair` changed (`None` without it).
    pub repair: Option<RepairReport>,
    /// The feature options the features were detected with.
    pub feature_options: FeatureOptions,
}

/// Reads the file named by the first positional argument and detects its features.
pub fn load(args: &Args) -> Result<Input, Error> {
    let path = args.positional(0, "MESH")?;
    let bytes = std::fs::read(path).map_err(|e| Error::invalid_option("MESH", format!("cannot read {path}: {e}")))?;
    let format = match args.text("format") {
        Some(name) => Some(Format::from_name(name).ok_or_else(|| Error::invalid_option("--format", format!("unknown format {name:?}")))?),
        None => Format::from_path(path),
    };
    let mut options = LoadOptions::DEFAULT.with_limits(limits(args)?);
    if let Some(tolerance) = args.value::<f64>("weld-tolerance")? {
        options.weld_tolerance = weld_tolerance(tolerance).map_err(|m| Error::invalid_option("--weld-tolerance", m))?;
    }
    if args.flag("repair") {
        options.repair = Some(RepairOptions::default().with_weld_tolerance(options.weld_tolerance));
    }
    let loaded = ricciquad::input::load_mesh_with_options(&bytes, format, &options)?;
    let (mesh, weld, repair) = (loaded.mesh, loaded.weld, loaded.repair);
    let feature_options = feature_options(args)?;
    let features = detect_features(&mesh, &feature_options)?;
    Ok(Input { mesh, features, weld, repair, feature_options })
}

/// `--max-faces N` and `--max-vertices N` over [`InputLimits::DEFAULT`].
fn limits(args: &Args) -> Result<InputLimits, Error> {
    let mut limits = InputLimits::DEFAULT;
    if let Some(n) = args.value::<usize>("max-faces")? {
        limits = limits.with_max_faces(n);
    }
    if let Some(n) = args.value::<usize>("max-vertices")? {
        limits = limits.with_max_vertices(n);
    }
    Ok(limits)
}

fn feature_options(args: &Args) -> Result<FeatureOptions, Error> {
    let mut options = FeatureOptions::default();
    if let Some(angle) = args.value::<f64>("feature-angle")? {
        options = options.with_angle_degrees(angle);
    }
    if let Some(k) = args.value::<usize>("min-curve-edges")? {
        options = options.with_min_curve_edges(k);
    }
    if let Some(file) = args.text("features") {
        let text = std::fs::read_to_string(file)
            .map_err(|e| Error::invalid_option("--features", format!("cannot read {file}: {e}")))?;
        options = options.with_user_edges(parse_feature_edges(&text)?, args.flag("replace-features"));
    }
    Ok(options)
}
