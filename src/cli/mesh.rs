//! `mesh`: the generated cage meshes as OBJ files.

use super::{Failure, create_dir};
use cagewear::model::Model;
use cagewear::scenario::LoadedScenario;
use std::path::Path;

/// `mesh`: the generated pocket (pocket frame) and guide surface (cage frame) as OBJ files.
pub fn mesh(loaded: &LoadedScenario, out: &Path) -> Result<(), Failure> {
    use cagewear::geometry::{generate, mesh};
    let model = Model::from_loaded(loaded);
    let c = &model.cage;
    let s = &loaded.scenario.cage;
    create_dir(out)?;
    let pocket = generate::ideal_pocket(
        c,
        model.balls.diameter,
        model.grooves.pitch_diameter,
        s.pocket.mesh_segments,
    )
    .map_err(Failure::run)?;
    let guide = generate::ideal_guide_surface(
        c,
        model.balls.count,
        model.balls.diameter,
        model.grooves.pitch_diameter,
        s.land_mesh_segments,
    )
    .map_err(Failure::run)?;
    let guide_name = match c.guidance {
        cagewear::scenario::Guidance::InnerLand => "cage_bore.obj",
        cagewear::scenario::Guidance::OuterLand => "cage_rim.obj",
    };
    let name = &loaded.scenario.name;
    let files = [
        (
            out.join("pocket.obj"),
            &pocket,
            format!(
                "cagewear: {name}: {:?} pocket, pocket frame (u axial, v circumferential, w radial), mm, at rest",
                c.pocket_shape
            ),
        ),
        (
            out.join(guide_name),
            &guide,
            format!(
                "cagewear: {name}: cage guiding surface, cage frame (x the cage axis, pocket 0 on +y), mm, at rest"
            ),
        ),
    ];
    for (path, m, comment) in &files {
        let report = mesh::validate(
            m,
            if path.ends_with("pocket.obj") {
                generate::pocket_orientation(c.pocket_shape)
            } else {
                generate::guide_surface_orientation(c.guidance)
            },
        )
        .map_err(Failure::run)?;
        mesh::write_obj(path, m, comment).map_err(Failure::run)?;
        say!(
            "wrote {} ({} triangles, area {:.3} mm^2)",
            path.display(),
            report.triangles,
            report.area * 1e6
        );
    }
    Ok(())
}
