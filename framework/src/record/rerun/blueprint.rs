//! The layout sent with the recording: a large 3D view with the time-series panels beside it,
//! and the time panel on `sim_time`.

use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial3DView, Tabs, TextLogView, TimePanel,
    TimeSeriesView, Vertical,
};

use rerun::RecordingStream;
use rerun::blueprint::BlueprintActivation;
use rerun::external::re_log_types::{BlueprintActivationCommand, StoreKind};
use rerun::external::re_sdk_types::blueprint::archetypes::{EyeControls3D, ViewBlueprint};
use rerun::log::{Chunk, LogMsg, RowId};
use rerun::time::{TimePoint, Timeline};

use super::plots::Plots;

/// The layout: the network in 3D on the left (three fifths of the width), and on the right two
/// rows: the first panel of the spec (the formation errors), and the others as tabs, a panel
/// with several plots as tabs of its own (the graph's panel with the log of its switches).
///
/// Two rows, not one per panel: a plot's legend is drawn inside the plot and cut at its
/// height, and five rows in a window 1000 points high left room for five names (a sixth agent
/// had no entry). A row of half the height lists about eighteen.
pub(super) fn layout(plots: &Plots) -> Blueprint {
    let mut rows: Vec<ContainerLike> = Vec::new();
    for group in &plots.groups {
        let mut views: Vec<ContainerLike> = group
            .plots
            .iter()
            .map(|&k| {
                let p = &plots.plots[k];
                TimeSeriesView::new(p.title.clone()).with_origin(format!("/{}", p.path)).into()
            })
            .collect();
        if let Some(log) = &group.log {
            views.push(TextLogView::new("Graph switches").with_origin(format!("/{log}")).into());
        }
        if views.len() == 1 {
            rows.extend(views.pop());
        } else {
            rows.push(Tabs::new(views).with_name(group.title.clone()).into());
        }
    }
    if rows.len() > 2 {
        let rest: Vec<ContainerLike> = rows.drain(1..).collect();
        rows.push(Tabs::new(rest).into());
    }
    let world: ContainerLike = Spatial3DView::new("Network").with_origin("/world").into();
    let root: ContainerLike = if rows.is_empty() {
        world
    } else {
        Horizontal::new([world, Vertical::new(rows).into()]).with_column_shares([3.0, 2.0]).into()
    };
    Blueprint::new(root)
        .with_time_panel(
            TimePanel::new()
                .with_timeline("sim_time")
                .with_state(PanelState::Collapsed)
                .with_play_state(PlayState::Following),
        )
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
}

/// Sends the layout, with the 3D view's camera at `eye` looking at `target`, z up.
///
/// The Rust blueprint API of rerun 0.36 has no setter for the 3D view's eye, but its blueprint
/// format has the `EyeControls3D` view property. So the layout is built as usual into a memory
/// sink, the 3D view is found among its messages, the property is added beside it, and the
/// whole is sent as one blueprint. Should anything of that not be found, the layout is sent
/// as it is and the viewer places the camera itself.
pub(super) fn send(
    rec: &RecordingStream,
    bp: &Blueprint,
    eye: [f32; 3],
    target: [f32; 3],
) -> rerun::RecordingStreamResult<()> {
    let activation = BlueprintActivation { make_active: true, make_default: true };
    match with_eye(bp, activation, eye, target) {
        Some((msgs, cmd)) => {
            rec.send_blueprint(msgs, cmd);
            Ok(())
        }
        None => bp.send(rec, activation),
    }
}

fn with_eye(
    bp: &Blueprint,
    activation: BlueprintActivation,
    eye: [f32; 3],
    target: [f32; 3],
) -> Option<(Vec<LogMsg>, BlueprintActivationCommand)> {
    let (mem, storage) = rerun::RecordingStreamBuilder::new("cohort").send_properties(false).memory().ok()?;
    bp.send(&mem, activation).ok()?;
    mem.flush_blocking().ok()?;
    let class = ViewBlueprint::descriptor_class_identifier().component;
    let (mut msgs, mut cmd, mut view) = (Vec::new(), None, None);
    for msg in storage.take() {
        match msg {
            LogMsg::BlueprintActivationCommand(c) => cmd = Some(c),
            msg if msg.store_id().kind() == StoreKind::Blueprint => {
                if let LogMsg::ArrowMsg(store, arrow) = &msg {
                    let chunk = Chunk::from_arrow_msg(arrow).ok()?;
                    let is_3d = chunk.iter_slices::<String>(class).any(|row| row.iter().any(|c| c.as_str() == "3D"));
                    if is_3d {
                        view = Some((store.clone(), chunk.entity_path().clone()));
                    }
                }
                msgs.push(msg);
            }
            _ => {}
        }
    }
    let (store, path) = view?;
    let eye_controls = EyeControls3D::new().with_position(eye).with_look_target(target).with_eye_up([0.0f32, 0.0, 1.0]);
    let chunk = Chunk::builder(format!("{path}/EyeControls3D"))
        .with_archetype(RowId::new(), TimePoint::from([(Timeline::new_sequence("blueprint"), 0)]), &eye_controls)
        .build()
        .ok()?;
    msgs.push(LogMsg::ArrowMsg(store, chunk.to_arrow_msg().ok()?));
    Some((msgs, cmd?))
}
