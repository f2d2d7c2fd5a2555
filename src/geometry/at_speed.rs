//! The cage's surfaces as the dynamics use them: the pocket and guide meshes, loaded from the
//! scenario's files or generated from its dimensions, validated (orientation, degenerate and
//! non-manifold triangles), then grown to the cage's speed.
//!
//! Growth: every vertex moves radially (from the cage axis) by the cage's centrifugal radial
//! displacement at its radius ([`crate::operating::cage_radial_displacement`]), so the pockets
//! move out with the pitch circle and open circumferentially by the hoop strain `u/r`, and the
//! bore grows away from the land. Each pocket's mesh is expressed in the frame of a pocket
//! centred on the grown pitch circle; pockets whose meshes are equal (all of them, as made)
//! are validated once and share one contact query ([`super::mesh::first_equal`]).

use super::GeometryError;
use super::generate::{self, PocketFrame};
use super::mesh::{self, Mesh};
use super::queries::PocketAxis;
use crate::model::Model;
use crate::operating::{self, elastic::ElasticError};
use crate::scenario::OperatingGeometryOptions;

#[derive(Debug, thiserror::Error)]
pub enum SurfacesError {
    #[error("{0}")]
    Geometry(#[from] GeometryError),
    #[error("{what} ({origin}): {source}")]
    Invalid {
        what: &'static str,
        origin: String,
        source: GeometryError,
    },
    #[error("cage growth: {0}")]
    Growth(#[from] ElasticError),
}

/// The cage's surfaces at rest, as made or as worn: one mesh per pocket (pocket frame) and the
/// guiding surface (cage frame). Wear changes these; growth is applied to them for each run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RestSurfaces {
    pub pockets: Vec<Mesh>,
    pub guide: Mesh,
}

/// Pocket and guide surfaces at rest and at speed.
#[derive(Debug, Clone)]
pub struct CageSurfaces {
    pub at_rest: RestSurfaces,
    /// Each pocket at speed, in the frame of its grown pocket.
    pub pocket_meshes: Vec<Mesh>,
    /// The pocket's axis (cylinder) or centre (sphere), pocket frame.
    pub pocket_axis: PocketAxis,
    /// Every pocket's frame in the cage, at speed.
    pub pocket_frames: Vec<PocketFrame>,
    /// The guiding surface (bore or rim) in the cage frame, at speed.
    pub guide_mesh: Mesh,
}

impl CageSurfaces {
    /// The surfaces of `model`'s cage as made (loaded from the scenario's files or generated),
    /// turning at `cage_speed` (rad/s).
    pub fn new(
        model: &Model,
        cage_speed: f64,
        options: &OperatingGeometryOptions,
    ) -> Result<Self, SurfacesError> {
        Self::from_rest(model, &Self::as_made(model)?, cage_speed, options)
    }

    /// The guiding surface as designed (the scenario's dimensions, its mesh segments), whatever
    /// mesh file the scenario gives: what a worn or measured guide is compared with.
    pub fn ideal_guide(model: &Model) -> Result<Mesh, SurfacesError> {
        let c = &model.cage;
        Ok(generate::ideal_guide_surface(
            c,
            model.balls.count,
            model.balls.diameter,
            model.grooves.pitch_diameter,
            model.cage_meshes.guide_segments,
        )?)
    }

    /// How much wider than the designed guide's the land clearance `guide` measures at rest,
    /// diametral, m: both measured alike over the land's stretches
    /// ([`super::land_faces::land_clearance`]), so the faceting's bias cancels at equal
    /// segments. Zero for the generated guide; a worn or measured guide file's own opening.
    pub fn guide_opening(model: &Model, guide: &Mesh) -> Result<f64, SurfacesError> {
        let land = model.guide_land();
        let measured = |guide: &Mesh| {
            super::land_faces::land_clearance(guide, &land.stretches, land.diameter, land.inner)
        };
        Ok(measured(guide) - measured(&Self::ideal_guide(model)?))
    }

    /// The pocket and guide meshes as made, validated.
    pub fn as_made(model: &Model) -> Result<RestSurfaces, SurfacesError> {
        let sources = &model.cage_meshes;
        let (c, z, d) = (&model.cage, model.balls.count, model.balls.diameter);
        let pitch_diameter = model.grooves.pitch_diameter;
        let pocket = match &sources.pocket_file {
            Some(path) => mesh::read_obj(path)?,
            None => generate::ideal_pocket(c, d, pitch_diameter, sources.pocket_segments)?,
        };
        let guide = match &sources.guide_file {
            Some(path) => mesh::read_obj(path)?,
            None => Self::ideal_guide(model)?,
        };
        let origin = |path: &Option<std::path::PathBuf>| match path {
            Some(p) => p.display().to_string(),
            None => "generated".to_string(),
        };
        let surfaces = RestSurfaces {
            pockets: vec![pocket; z],
            guide,
        };
        surfaces.validate(
            model,
            &origin(&sources.pocket_file),
            &origin(&sources.guide_file),
        )?;
        Ok(surfaces)
    }

    /// The given rest surfaces (as made or worn), grown to `cage_speed`.
    pub fn from_rest(
        model: &Model,
        rest: &RestSurfaces,
        cage_speed: f64,
        options: &OperatingGeometryOptions,
    ) -> Result<Self, SurfacesError> {
        let z = model.balls.count;
        let pitch = 0.5 * model.grooves.pitch_diameter;
        let u = |r: f64| operating::cage_radial_displacement(model, cage_speed, options, r);
        let grown_pitch = pitch + u(pitch)?;
        // Growth is axisymmetric: every pocket grows as pocket 0 would in its own frame.
        let rest_frame = generate::pocket_to_cage(0, z, pitch)?;
        let speed_frame = generate::pocket_to_cage(0, z, grown_pitch)?;
        let mut pocket_meshes = Vec::with_capacity(z);
        for at_rest in &rest.pockets {
            let mut grown = at_rest.clone();
            for v in &mut grown.vertices {
                *v = speed_frame.to_pocket(grow(rest_frame.to_cage(*v), &u)?);
            }
            pocket_meshes.push(grown);
        }
        let mut guide_mesh = rest.guide.clone();
        for v in &mut guide_mesh.vertices {
            *v = grow(*v, &u)?;
        }
        Ok(Self {
            at_rest: rest.clone(),
            pocket_meshes,
            pocket_axis: PocketAxis::for_shape(model.cage.pocket_shape),
            pocket_frames: (0..z)
                .map(|j| generate::pocket_to_cage(j, z, grown_pitch))
                .collect::<Result<_, _>>()?,
            guide_mesh,
        })
    }
}

impl RestSurfaces {
    /// Every mesh checked for orientation, degenerate and non-manifold triangles (a pocket
    /// equal to one before it, as those of a cage as made are, by that one's check);
    /// `pockets` and `guide` name where they came from for the message.
    pub fn validate(&self, model: &Model, pockets: &str, guide: &str) -> Result<(), SurfacesError> {
        let first = mesh::first_equal(&self.pockets);
        for (j, p) in self
            .pockets
            .iter()
            .enumerate()
            .filter(|&(j, _)| first[j] == j)
        {
            mesh::validate(p, generate::pocket_orientation(model.cage.pocket_shape)).map_err(
                |source| SurfacesError::Invalid {
                    what: "pocket mesh",
                    origin: format!("{pockets}, pocket {j}"),
                    source,
                },
            )?;
        }
        mesh::validate(
            &self.guide,
            generate::guide_surface_orientation(model.cage.guidance),
        )
        .map_err(|source| SurfacesError::Invalid {
            what: "guide surface mesh",
            origin: guide.to_string(),
            source,
        })?;
        Ok(())
    }
}

/// A cage-frame point moved radially by `u(r)`.
fn grow(
    p: [f64; 3],
    u: &impl Fn(f64) -> Result<f64, ElasticError>,
) -> Result<[f64; 3], ElasticError> {
    let r = p[1].hypot(p[2]);
    if r == 0.0 {
        return Ok(p);
    }
    let scale = (r + u(r)?) / r;
    Ok([p[0], p[1] * scale, p[2] * scale])
}
