//! The terminal UI of `mantis monitor`: the tree coloured by status, the running path, the
//! blackboard, the perceived objects and the last grasp plan. Keys: `q` or Esc quits,
//! arrows and PageUp/PageDown scroll the tree.

use std::process::ExitCode;
use std::time::Duration;

use interfaces::{Keys, NodeStatus};
use ratatui::Frame;
use ratatui::crossterm::event::{self, Event as TermEvent, KeyCode, KeyEventKind, KeyModifiers};
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Wrap};
use tokio::sync::mpsc::UnboundedReceiver;

use super::state::{Event, RunState};

fn status_style(status: NodeStatus) -> Style {
    match status {
        NodeStatus::Running => Style::new().fg(Color::Yellow).add_modifier(Modifier::BOLD),
        NodeStatus::Success => Style::new().fg(Color::Green),
        NodeStatus::Failure => Style::new().fg(Color::Red).add_modifier(Modifier::BOLD),
        NodeStatus::Skipped => Style::new().fg(Color::DarkGray),
        NodeStatus::Idle => Style::new().fg(Color::Gray),
    }
}

fn tree_lines(state: &RunState) -> Vec<Line<'_>> {
    let Some(s) = &state.structure else {
        return vec![Line::from("waiting for the tree's structure…")];
    };
    s.nodes
        .iter()
        .map(|n| {
            let uid = n.uid as usize;
            let status = state.status.get(uid).copied().unwrap_or_default();
            let indent = "  ".repeat(state.depth.get(uid).copied().unwrap_or(0));
            let label = if n.name == n.registration_id {
                n.name.clone()
            } else {
                format!("{} ({})", n.name, n.registration_id)
            };
            Line::from(vec![
                Span::raw(indent),
                Span::styled(format!("{label} "), status_style(status)),
                Span::styled(status.as_str(), status_style(status)),
            ])
        })
        .collect()
}

fn header_lines<'a>(state: &'a RunState, keys: &Keys) -> Vec<Line<'a>> {
    let connection = match (state.alive, &state.waiting) {
        (true, _) => Span::styled("executive alive", Style::new().fg(Color::Green)),
        (false, Some(why)) => Span::styled(why.clone(), Style::new().fg(Color::Red)),
        (false, None) => Span::styled("no executive (waiting)", Style::new().fg(Color::Red)),
    };
    let mut lines = vec![Line::from(vec![
        Span::raw(format!("robot {}  ", keys.robot())),
        connection,
        Span::raw(format!(
            "  run {}  transitions {}  lost {}",
            state.run_id.map_or("-".to_owned(), |r| r.to_string()),
            state.transitions,
            state.lost
        )),
    ])];
    for path in state.running_paths() {
        lines.push(Line::styled(
            format!("▶ {path}"),
            status_style(NodeStatus::Running),
        ));
    }
    if let Some(o) = &state.outcome {
        let text = match &o.reason {
            Some(r) => format!("outcome {}: {r}", o.status),
            None => format!("outcome {}", o.status),
        };
        lines.push(Line::styled(text, status_style(o.status)));
    }
    lines
}

fn blackboard_lines(state: &RunState) -> Vec<Line<'_>> {
    state
        .blackboard
        .iter()
        .map(|((scope, key), value)| {
            let name = if scope == "/" {
                key.clone()
            } else {
                format!("{scope}:{key}")
            };
            Line::from(vec![
                Span::styled(name, Style::new().add_modifier(Modifier::BOLD)),
                Span::raw(format!(
                    " = {}",
                    super::plain::shortened(value, super::plain::VALUE_LIMIT)
                )),
            ])
        })
        .collect()
}

fn scene_lines(state: &RunState) -> Vec<Line<'_>> {
    let mut lines = Vec::new();
    match &state.scene {
        None => lines.push(Line::from("no scene yet")),
        Some(s) => {
            let plane = s.plane.as_ref().map_or("no plane".to_owned(), |p| {
                format!("plane at {:.3} m ({} inliers)", p.height_m, p.inliers)
            });
            lines.push(Line::from(format!("frame {}: {plane}", s.frame_sequence)));
            for o in &s.objects {
                let [x, y, z] = o.centroid_m;
                let [l, w, h] = o.extents_m;
                lines.push(Line::from(format!(
                    "  object {} at ({x:.2}, {y:.2}, {z:.2}) m, {:.0}×{:.0}×{:.0} mm",
                    o.id,
                    l * 1e3,
                    w * 1e3,
                    h * 1e3
                )));
            }
        }
    }
    match &state.plan {
        None => lines.push(Line::from("no grasp plan yet")),
        Some(p) => {
            let chosen = p.chosen.map_or("no feasible grasp".to_owned(), |g| {
                format!(
                    "{} grasp, {} arm, score {:.2}",
                    g.kind,
                    g.arm.as_str(),
                    g.score
                )
            });
            let rejected: Vec<String> =
                p.rejected.iter().map(|(r, n)| format!("{r} {n}")).collect();
            lines.push(Line::from(format!(
                "plan: {chosen}; {} candidates, rejected: {}",
                p.candidate_count,
                if rejected.is_empty() {
                    "none".to_owned()
                } else {
                    rejected.join(", ")
                }
            )));
        }
    }
    if let Some(c) = &state.last_call {
        let result = c.error.as_deref().unwrap_or("ok");
        lines.push(Line::from(format!(
            "last call {} {:.1} ms: {result}",
            c.key, c.latency_ms
        )));
    }
    lines
}

/// Draws the whole screen; `scroll` is the first tree line shown.
pub fn render(frame: &mut Frame<'_>, state: &RunState, keys: &Keys, scroll: u16) {
    let [header, body] =
        Layout::vertical([Constraint::Length(4), Constraint::Min(3)]).areas(frame.area());
    let [tree, side] =
        Layout::horizontal([Constraint::Percentage(55), Constraint::Percentage(45)]).areas(body);
    let [board, scene] =
        Layout::vertical([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(side);
    let panel = |title: &'static str, lines: Vec<Line<'_>>, area: Rect, frame: &mut Frame<'_>| {
        frame.render_widget(
            Paragraph::new(lines)
                .block(Block::bordered().title(title))
                .wrap(Wrap { trim: false }),
            area,
        );
    };
    panel(
        "mantis monitor (q quits)",
        header_lines(state, keys),
        header,
        frame,
    );
    frame.render_widget(
        Paragraph::new(tree_lines(state))
            .block(Block::bordered().title("tree"))
            .scroll((scroll, 0)),
        tree,
    );
    panel("blackboard", blackboard_lines(state), board, frame);
    panel("perception and planning", scene_lines(state), scene, frame);
}

/// What a key press asks for.
enum Key {
    Quit,
    Scroll(i32),
}

fn read_keys(keys: tokio::sync::mpsc::UnboundedSender<Key>) {
    loop {
        match event::poll(Duration::from_millis(100)) {
            Ok(true) => {}
            Ok(false) => {
                if keys.is_closed() {
                    return;
                }
                continue;
            }
            Err(_) => return,
        }
        let Ok(TermEvent::Key(k)) = event::read() else {
            continue;
        };
        if k.kind != KeyEventKind::Press {
            continue;
        }
        let key = match k.code {
            KeyCode::Char('q') | KeyCode::Esc => Key::Quit,
            KeyCode::Char('c') if k.modifiers.contains(KeyModifiers::CONTROL) => Key::Quit,
            KeyCode::Up => Key::Scroll(-1),
            KeyCode::Down => Key::Scroll(1),
            KeyCode::PageUp => Key::Scroll(-20),
            KeyCode::PageDown => Key::Scroll(20),
            _ => continue,
        };
        if keys.send(key).is_err() {
            return;
        }
    }
}

/// Runs the terminal UI until `q` (or the outcome, with `until_outcome`).
pub async fn show(
    mut events: UnboundedReceiver<Event>,
    keys: &Keys,
    until_outcome: bool,
) -> anyhow::Result<ExitCode> {
    let mut terminal = ratatui::try_init()?;
    let (key_tx, mut key_rx) = tokio::sync::mpsc::unbounded_channel();
    let reader = std::thread::spawn(move || read_keys(key_tx));
    let mut state = RunState::default();
    let mut scroll: u16 = 0;
    let mut redraw = tokio::time::interval(Duration::from_millis(100));
    let code = loop {
        tokio::select! {
            e = events.recv() => match e {
                Some(e) => {
                    state.apply(&e);
                    if let (true, Event::Outcome(o)) = (until_outcome, &e) {
                        break super::outcome_code(o.status);
                    }
                }
                None => break ExitCode::SUCCESS,
            },
            k = key_rx.recv() => match k {
                Some(Key::Scroll(d)) => {
                    scroll = u16::try_from((i32::from(scroll) + d).max(0)).unwrap_or(u16::MAX);
                }
                Some(Key::Quit) | None => break ExitCode::SUCCESS,
            },
            _ = redraw.tick() => {
                if let Err(e) = terminal.draw(|f| render(f, &state, keys, scroll)) {
                    ratatui::restore();
                    return Err(e.into());
                }
            }
        }
    };
    ratatui::restore();
    drop(key_rx);
    let _ = reader.join();
    Ok(code)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use interfaces::{NodeTransition, TreeNodeInfo, TreeStructure};
    use ratatui::Terminal;
    use ratatui::backend::TestBackend;

    fn node(uid: u32, parent: Option<u32>, name: &str, path: &str) -> TreeNodeInfo {
        TreeNodeInfo {
            uid,
            parent,
            name: name.to_owned(),
            registration_id: name.to_owned(),
            kind: "action".to_owned(),
            path: path.to_owned(),
            ports: Vec::new(),
        }
    }

    #[test]
    fn the_screen_shows_the_tree_and_the_running_path() {
        let keys = Keys::new("cosero").unwrap();
        let mut state = RunState::default();
        state.apply(&Event::Alive(true));
        state.apply(&Event::Structure(TreeStructure {
            run_id: 5,
            tree_id: "Fetch".to_owned(),
            nodes: vec![
                node(0, None, "Sequence", "Sequence"),
                node(1, Some(0), "ApproachTable", "Sequence/ApproachTable"),
            ],
        }));
        for (sequence, uid) in [(0, 0), (1, 1)] {
            state.apply(&Event::Transition(NodeTransition {
                run_id: 5,
                sequence,
                stamp_s: 0.1,
                uid,
                path: String::new(),
                previous: NodeStatus::Idle,
                status: NodeStatus::Running,
                reason: None,
            }));
        }
        let mut terminal = Terminal::new(TestBackend::new(100, 20)).unwrap();
        terminal.draw(|f| render(f, &state, &keys, 0)).unwrap();
        let screen: String = terminal
            .backend()
            .buffer()
            .content()
            .iter()
            .map(|c| c.symbol())
            .collect();
        assert!(screen.contains("executive alive"), "{screen}");
        assert!(screen.contains("▶ Sequence/ApproachTable"), "{screen}");
        assert!(screen.contains("  ApproachTable RUNNING"), "{screen}");
        assert!(screen.contains("no scene yet"), "{screen}");
    }
}
