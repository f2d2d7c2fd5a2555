//! The default layout of `run.rrd` (a Rerun blueprint), written as blueprint archetypes
//! because the SDK's blueprint builder has no cameras, plot time ranges or per-entity
//! visibility. What it shows, top to bottom:
//!
//! - the worn cage (its depth points and the colour legend, in the cage's frame) beside the
//!   bearing seen along its axis (x), both about a third of the window;
//! - the plots against wear time in tabs (their whole history), beside the fast-loop plots in
//!   tabs (the last [`Layout::window_s`] seconds, a few shaft revolutions, before the time
//!   cursor). Each fast-loop plot holds ball 0, the opposite ball and the largest over the
//!   balls (or pockets); every ball's series (`all`) are in the view too, hidden: the eye of
//!   that entity in the blueprint panel shows them.
//!
//! It opens on `sim_time` following the end of the recording: the last epoch's worn cage and
//! the bearing as the last fast loop ended. The views read the same on `wear_time`, where each
//! epoch's last revolutions end at the wear time its slow step reached
//! ([`super::rerun`]).

use super::rerun::{SIM_TIME, WEAR_TIME};
use re_sdk_types::blueprint::archetypes as bp;
use re_sdk_types::blueprint::components as bpc;
use rerun::datatypes::{TimeInt, TimeRange, TimeRangeBoundary, VisibleTimeRange};
use rerun::{RecordingStream, RecordingStreamBuilder, RecordingStreamResult};

/// What the layout needs to know about the recording.
#[derive(Debug, Clone)]
pub struct Layout {
    /// Balls (and pockets) in the bearing.
    pub balls: usize,
    /// A wear run (`run`): the worn-cage view and the wear-time plots; otherwise (`dynamics`)
    /// the cage as made and the fast-loop plots only.
    pub wear: bool,
    /// Where the colour scale ends and why, for the worn-cage view's title.
    pub scale: String,
    /// The fast-loop plots' window before the cursor, s.
    pub window_s: f64,
    /// Camera of the worn-cage view (cage frame) and of the bearing view (bearing frame):
    /// eye position, look target, up, m.
    pub cage_eye: Eye,
    pub bearing_eye: Eye,
}

#[derive(Debug, Clone, Copy)]
pub struct Eye {
    pub position: [f32; 3],
    pub target: [f32; 3],
    pub up: [f32; 3],
}

/// The ball opposite ball 0 (half-way round).
pub fn opposite(balls: usize) -> usize {
    balls / 2
}

/// Sends the layout into `rec` as the blueprint in use and the default (what "reset" goes back
/// to). In use, not only the default: a default blueprint that reaches the viewer after the
/// first data is not used, the viewer makes one up. A recording that turns out to be a lone
/// fast loop sends a second layout, which replaces the wear run's it started with.
pub fn send(rec: &RecordingStream, layout: &Layout) -> RecordingStreamResult<()> {
    let (bp_rec, storage) = RecordingStreamBuilder::new("cagewear")
        .blueprint()
        .memory()?;
    bp_rec.set_log_time_enabled(false);
    bp_rec.set_time_sequence("blueprint", 0);
    let mut b = Builder {
        rec: &bp_rec,
        next: 0,
    };
    b.layout(layout)?;
    let msgs = storage.take();
    let blueprint_id = msgs.iter().find_map(|m| match m {
        rerun::log::LogMsg::SetStoreInfo(info) => Some(info.info.store_id.clone()),
        _ => None,
    });
    if let Some(blueprint_id) = blueprint_id {
        rec.send_blueprint(
            msgs,
            rerun::external::re_log_types::BlueprintActivationCommand {
                blueprint_id,
                make_active: true,
                make_default: true,
            },
        );
    }
    Ok(())
}

struct Builder<'a> {
    rec: &'a RecordingStream,
    next: u64,
}

/// A view's contents and settings.
struct View<'a> {
    class: &'a str,
    name: String,
    origin: &'a str,
    contents: Vec<String>,
}

impl Builder<'_> {
    fn id(&mut self) -> String {
        self.next += 1;
        format!("00000000-0000-4000-8000-{:012x}", self.next)
    }

    fn layout(&mut self, l: &Layout) -> RecordingStreamResult<()> {
        let cage = self.cage_view(l)?;
        let bearing = self.bearing_view(l)?;
        let top = self.container(
            bpc::ContainerKind::Horizontal,
            &[cage, bearing],
            &[1.0, 1.0],
        )?;
        let fast = self.fast_loop_tabs(l)?;
        let bottom = if l.wear {
            let wear = self.wear_tabs()?;
            self.container(bpc::ContainerKind::Horizontal, &[wear, fast], &[1.0, 1.0])?
        } else {
            fast
        };
        let root = self.container(bpc::ContainerKind::Vertical, &[top, bottom], &[1.1, 1.0])?;
        let root_id = root.trim_start_matches("container/").to_string();
        self.rec.log(
            "viewport",
            &bp::ViewportBlueprint::new()
                .with_root_container(bpc::RootContainer(rerun::datatypes::Uuid::from(
                    uuid_bytes(&root_id),
                )))
                .with_auto_layout(false)
                .with_auto_views(false),
        )?;
        let collapsed = |name: &str| -> RecordingStreamResult<()> {
            self.rec.log(
                name,
                &bp::PanelBlueprint::new().with_state(bpc::PanelState::Collapsed),
            )
        };
        collapsed("blueprint_panel")?;
        collapsed("selection_panel")?;
        self.rec.log(
            "time_panel",
            &bp::TimePanelBlueprint::new()
                .with_state(bpc::PanelState::Collapsed)
                .with_timeline(bpc::TimelineName::from(SIM_TIME))
                .with_play_state(bpc::PlayState::Following)
                // Real time would be a blur at this speed: a cage revolution takes seconds.
                .with_playback_speed(bpc::PlaybackSpeed(rerun::datatypes::Float64(
                    (0.1 * l.window_s).min(1.0),
                ))),
        )?;
        Ok(())
    }

    fn view(&mut self, v: View<'_>) -> RecordingStreamResult<String> {
        let path = format!("view/{}", self.id());
        self.rec.log(
            format!("{path}/ViewContents"),
            &bp::ViewContents::new(
                v.contents
                    .iter()
                    .map(|q| bpc::QueryExpression(q.as_str().into())),
            ),
        )?;
        self.rec.log(
            path.as_str(),
            &bp::ViewBlueprint::new(bpc::ViewClass(v.class.into()))
                .with_display_name(rerun::components::Name(v.name.into()))
                .with_space_origin(v.origin),
        )?;
        Ok(path)
    }

    fn container(
        &mut self,
        kind: bpc::ContainerKind,
        children: &[String],
        shares: &[f32],
    ) -> RecordingStreamResult<String> {
        let path = format!("container/{}", self.id());
        let mut c = bp::ContainerBlueprint::new(kind).with_contents(
            children
                .iter()
                .map(|c| bpc::IncludedContent(c.as_str().into())),
        );
        match kind {
            bpc::ContainerKind::Horizontal => {
                c = c.with_col_shares(shares.iter().map(|s| bpc::ColumnShare((*s).into())));
            }
            bpc::ContainerKind::Vertical => {
                c = c.with_row_shares(shares.iter().map(|s| bpc::RowShare((*s).into())));
            }
            _ => {
                if let Some(first) = children.first() {
                    c = c.with_active_tab(bpc::ActiveTab(first.as_str().into()));
                }
            }
        }
        self.rec.log(path.as_str(), &c)?;
        Ok(path)
    }

    fn eye(&self, view: &str, e: &Eye) -> RecordingStreamResult<()> {
        self.rec.log(
            format!("{view}/EyeControls3D"),
            &bp::EyeControls3D::new()
                .with_kind(bpc::Eye3DKind::Orbital)
                .with_position(e.position)
                .with_look_target(e.target)
                .with_eye_up(e.up),
        )?;
        self.rec.log(
            format!("{view}/LineGrid3D"),
            &bp::LineGrid3D::new().with_visible(false),
        )
    }

    /// The worn cage in its own frame: the depth points (hover one for its depth in µm) and
    /// the legend; for `dynamics` the cage as made.
    fn cage_view(&mut self, l: &Layout) -> RecordingStreamResult<String> {
        let (name, contents) = if l.wear {
            (
                format!("Worn cage, depth {} (hover a point: its µm)", l.scale),
                vec![
                    "+ /bearing/cage/depth/**".to_string(),
                    "+ /bearing/cage/legend/**".to_string(),
                ],
            )
        } else {
            (
                "Cage (as made)".to_string(),
                vec![
                    "+ /bearing/cage/pockets/**".to_string(),
                    "+ /bearing/cage/guide/**".to_string(),
                ],
            )
        };
        let v = self.view(View {
            class: "3D",
            name,
            origin: "/bearing/cage",
            contents,
        })?;
        self.eye(&v, &l.cage_eye)?;
        Ok(v)
    }

    /// The bearing seen along its axis: races, balls spinning, the cage (coloured by wear).
    fn bearing_view(&mut self, l: &Layout) -> RecordingStreamResult<String> {
        let v = self.view(View {
            class: "3D",
            name: "Bearing, along its axis (x toward you, y right)".into(),
            origin: "/bearing",
            contents: vec![
                "+ $origin/**".into(),
                "- /bearing/cage/depth/**".into(),
                "- /bearing/cage/legend/**".into(),
            ],
        })?;
        self.eye(&v, &l.bearing_eye)?;
        Ok(v)
    }

    /// A time series view of `shown` entities (and `hidden` ones, in the view but not drawn),
    /// its x axis `range`.
    fn plot(
        &mut self,
        name: &str,
        shown: &[String],
        hidden: &[String],
        range: TimeRange,
        query: Option<TimeRange>,
    ) -> RecordingStreamResult<String> {
        let contents = shown
            .iter()
            .chain(hidden)
            .map(|p| format!("+ {p}"))
            .collect();
        let v = self.view(View {
            class: "TimeSeries",
            name: name.into(),
            origin: "/",
            contents,
        })?;
        for p in hidden {
            self.rec.log(
                format!("{v}/ViewContents/overrides{p}/visualizers"),
                &bp::EntityBehavior::new().with_visible(false),
            )?;
        }
        self.rec.log(
            format!("{v}/TimeAxis"),
            &bp::TimeAxis::new().with_view_range(bpc::TimeRange(range)),
        )?;
        if let Some(q) = query {
            self.rec.log(
                format!("{v}/VisibleTimeRanges"),
                &bp::VisibleTimeRanges::new([SIM_TIME, WEAR_TIME].map(|t| {
                    bpc::VisibleTimeRange(VisibleTimeRange {
                        timeline: t.into(),
                        range: q,
                    })
                })),
            )?;
        }
        self.rec.log(
            format!("{v}/PlotLegend"),
            &bp::PlotLegend::new().with_corner(bpc::Corner2D::LeftTop),
        )?;
        Ok(v)
    }

    /// The fast-loop plots: the last `window_s` before the cursor, on either timeline.
    fn fast_loop_tabs(&mut self, l: &Layout) -> RecordingStreamResult<String> {
        let window = TimeRange {
            start: TimeRangeBoundary::CursorRelative(TimeInt(-((l.window_s * 1e9) as i64))),
            end: TimeRangeBoundary::CursorRelative(TimeInt(0)),
        };
        let (first, other) = (0, opposite(l.balls));
        let per = |quantity: &str, prefix: &str, with_largest: bool| {
            let path = |j: usize| format!("/plots/{quantity}/{prefix}_{j:02}");
            let mut shown = vec![path(first), path(other)];
            if with_largest {
                shown.push(format!("/plots/{quantity}/largest"));
            }
            (shown, vec![format!("/plots/{quantity}/all")])
        };
        let mut tabs = Vec::new();
        let groups = [
            ("Ball/race loads", "loads", "ball", true),
            ("Contact angles", "contact_angles", "ball", false),
            ("Slip speeds", "slip", "ball", true),
            ("Pocket forces", "pockets", "pocket", true),
        ];
        for (name, quantity, prefix, largest) in groups {
            let (shown, hidden) = per(quantity, prefix, largest);
            tabs.push(self.plot(
                &format!(
                    "{name}: {prefix} 0, {prefix} {other}{}",
                    if largest { ", largest" } else { "" }
                ),
                &shown,
                &hidden,
                window,
                Some(window),
            )?);
        }
        for (name, path) in [
            ("Cage speed and whirl", "/plots/cage/speed"),
            ("Cage orbit radius", "/plots/cage/orbit_radius"),
            ("Land force", "/plots/land"),
            ("Power loss", "/plots/power"),
            ("Wear rates (time-averaged)", "/plots/wear_rates"),
        ] {
            tabs.push(self.plot(name, &[path.into()], &[], window, Some(window))?);
        }
        self.container(bpc::ContainerKind::Tabs, &tabs, &[])
    }

    /// The plots against wear time (logged on `sim_time` too): their whole history.
    fn wear_tabs(&mut self) -> RecordingStreamResult<String> {
        let whole = TimeRange {
            start: TimeRangeBoundary::Infinite,
            end: TimeRangeBoundary::Infinite,
        };
        let mut tabs = Vec::new();
        for (name, path) in [
            ("Clearances", "/epochs/clearance"),
            ("Deepest wear", "/epochs/depth"),
            ("Cage wear rates", "/epochs/wear_rate"),
            ("Stability", "/epochs/stability"),
            ("Pocket collision forces", "/epochs/pocket_force"),
            ("Epoch boundaries", "/epochs/epoch"),
        ] {
            tabs.push(self.plot(name, &[format!("{path}/**")], &[], whole, None)?);
        }
        let log = self.view(View {
            class: "TextLog",
            name: "Epochs".into(),
            origin: "/epochs/log",
            contents: vec!["+ $origin/**".into()],
        })?;
        tabs.push(log);
        self.container(bpc::ContainerKind::Tabs, &tabs, &[])
    }
}

/// The 16 bytes of a UUID written as 8-4-4-4-12 hex digits.
fn uuid_bytes(text: &str) -> [u8; 16] {
    let hex: String = text.chars().filter(|c| *c != '-').collect();
    let mut out = [0u8; 16];
    for (k, byte) in out.iter_mut().enumerate() {
        *byte = u8::from_str_radix(&hex[2 * k..2 * k + 2], 16).unwrap_or(0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uuid_text_to_bytes() {
        assert_eq!(
            uuid_bytes("00000000-0000-4000-8000-00000000002a"),
            [0, 0, 0, 0, 0, 0, 0x40, 0, 0x80, 0, 0, 0, 0, 0, 0, 0x2a]
        );
        assert_eq!(opposite(12), 6);
        assert_eq!(opposite(13), 6);
    }
}
