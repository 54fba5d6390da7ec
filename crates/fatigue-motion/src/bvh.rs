//! Biovision Hierarchy (BVH) reader: a joint tree with offsets and channels, then one line of
//! channel values per frame.
//!
//! Accepted beyond the strict format: any rotation order, position channels on any joint,
//! several roots, End Sites, CRLF line ends, tabs, exponent notation, braces on the same line
//! as a keyword, joint names with spaces. Every error names the file and the 1-based line.

use std::path::{Path, PathBuf};

use glam::{DQuat, DVec3, Vec3};

use crate::error::MotionError;

/// Deepest joint nesting accepted. Real skeletons are a few dozen deep; the limit keeps the
/// recursive parser from overflowing the stack on a hostile file.
const MAX_JOINT_DEPTH: usize = 256;

/// One value a frame line carries for a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    Xposition,
    Yposition,
    Zposition,
    Xrotation,
    Yrotation,
    Zrotation,
}

impl Channel {
    fn from_token(token: &str) -> Option<Channel> {
        Some(match token.to_ascii_lowercase().as_str() {
            "xposition" => Channel::Xposition,
            "yposition" => Channel::Yposition,
            "zposition" => Channel::Zposition,
            "xrotation" => Channel::Xrotation,
            "yrotation" => Channel::Yrotation,
            "zrotation" => Channel::Zrotation,
            _ => return None,
        })
    }
}

#[derive(Debug, Clone)]
pub struct BvhJoint {
    pub name: String,
    /// Index of the parent in [`Bvh::joints`]; None for a root.
    pub parent: Option<usize>,
    /// Rest translation from the parent, in file units.
    pub offset: DVec3,
    /// Channels in the order their values appear on a frame line.
    pub channels: Vec<Channel>,
    /// Index of this joint's first value on a frame line.
    pub first_channel: usize,
    /// The End Site's offset, when the joint ends a chain.
    pub end_site: Option<DVec3>,
}

/// A joint's transform relative to its parent at one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalTransform {
    pub translation: DVec3,
    pub rotation: DQuat,
}

/// A joint's transform in the file's world space (file units and axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldTransform {
    pub position: DVec3,
    pub rotation: DQuat,
}

#[derive(Debug, Clone)]
pub struct Bvh {
    /// The file this came from, for messages.
    pub source: PathBuf,
    /// Parents before children, in file order.
    pub joints: Vec<BvhJoint>,
    /// Seconds per frame.
    pub frame_time: f64,
    /// `[frame][channel]`: values, rotations in degrees, positions in file units.
    pub frames: Vec<Vec<f64>>,
}

pub fn read_bvh(path: impl AsRef<Path>) -> Result<Bvh, MotionError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| MotionError::io(path, e))?;
    parse_bvh(&text, path)
}

pub fn parse_bvh(text: &str, source: &Path) -> Result<Bvh, MotionError> {
    Parser::new(text, source).parse()
}

impl Bvh {
    pub fn fps(&self) -> f64 {
        1.0 / self.frame_time
    }

    pub fn frame_count(&self) -> usize {
        self.frames.len()
    }

    /// Duration from the first frame to the last, in seconds.
    pub fn duration_s(&self) -> f64 {
        self.frame_time * self.frames.len().saturating_sub(1) as f64
    }

    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    pub fn channel_count(&self) -> usize {
        self.joints.iter().map(|j| j.channels.len()).sum()
    }

    /// Local transforms at `frame`. Panics if `frame >= frame_count()`, like slice indexing.
    pub fn local_transforms(&self, frame: usize) -> Vec<LocalTransform> {
        self.local_transforms_from(Some(&self.frames[frame]))
    }

    /// Local transforms of the rest pose: offsets only, every channel zero.
    pub fn rest_local_transforms(&self) -> Vec<LocalTransform> {
        self.local_transforms_from(None)
    }

    /// Local transforms at a fractional frame: rotations slerped, translations lerped between the
    /// two neighbouring frames; clamped to the take.
    pub fn sample_local_transforms(&self, frame: f64) -> Vec<LocalTransform> {
        let last = self.frames.len().saturating_sub(1);
        let frame = frame.clamp(0.0, last as f64);
        let before = frame.floor() as usize;
        let after = (before + 1).min(last);
        let t = frame - before as f64;
        let a = self.local_transforms(before);
        if t == 0.0 || after == before {
            return a;
        }
        let b = self.local_transforms(after);
        a.iter()
            .zip(&b)
            .map(|(a, b)| LocalTransform {
                translation: a.translation.lerp(b.translation, t),
                rotation: slerp_shortest(a.rotation, b.rotation, t),
            })
            .collect()
    }

    /// Forward kinematics: each joint's world transform, in file units and file axes.
    pub fn world_transforms_of(&self, locals: &[LocalTransform]) -> Vec<WorldTransform> {
        let mut world: Vec<WorldTransform> = Vec::with_capacity(locals.len());
        for (joint, local) in self.joints.iter().zip(locals) {
            let placed = match joint.parent {
                Some(p) => {
                    let parent = world[p];
                    WorldTransform {
                        position: parent.position + parent.rotation * local.translation,
                        rotation: parent.rotation * local.rotation,
                    }
                }
                None => WorldTransform {
                    position: local.translation,
                    rotation: local.rotation,
                },
            };
            world.push(placed);
        }
        world
    }

    /// Joint positions at `frame` by forward kinematics, in file units and file axes.
    pub fn world_positions(&self, frame: usize) -> Vec<Vec3> {
        self.world_transforms_of(&self.local_transforms(frame))
            .iter()
            .map(|w| w.position.as_vec3())
            .collect()
    }

    fn local_transforms_from(&self, values: Option<&[f64]>) -> Vec<LocalTransform> {
        self.joints
            .iter()
            .map(|joint| {
                let mut translation = joint.offset;
                let mut rotation = DQuat::IDENTITY;
                let Some(values) = values else {
                    return LocalTransform {
                        translation,
                        rotation,
                    };
                };
                for (k, channel) in joint.channels.iter().enumerate() {
                    let v = values[joint.first_channel + k];
                    // Position channels replace the offset on their axis: exporters that write six
                    // channels on every joint repeat the offset there, so adding would double it.
                    // Rotations compose in the order listed (intrinsic), e.g. Z Y X -> Rz * Ry * Rx.
                    match channel {
                        Channel::Xposition => translation.x = v,
                        Channel::Yposition => translation.y = v,
                        Channel::Zposition => translation.z = v,
                        Channel::Xrotation => rotation *= DQuat::from_rotation_x(v.to_radians()),
                        Channel::Yrotation => rotation *= DQuat::from_rotation_y(v.to_radians()),
                        Channel::Zrotation => rotation *= DQuat::from_rotation_z(v.to_radians()),
                    }
                }
                LocalTransform {
                    translation,
                    rotation,
                }
            })
            .collect()
    }
}

/// Slerp that always takes the short way round (q and -q are the same rotation).
pub(crate) fn slerp_shortest(a: DQuat, b: DQuat, t: f64) -> DQuat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    a.slerp(b, t).normalize()
}

/// A word of the hierarchy section with the line it is on.
#[derive(Debug, Clone, Copy)]
struct Token<'a> {
    text: &'a str,
    line: usize,
}

struct Parser<'a> {
    source: &'a Path,
    lines: Vec<&'a str>,
}

impl<'a> Parser<'a> {
    fn new(text: &'a str, source: &'a Path) -> Self {
        // `str::lines` already strips "\r\n"; a stray '\r' (old Mac files) also ends a line.
        let lines = text.lines().flat_map(|l| l.split('\r')).collect();
        Parser { source, lines }
    }

    fn error(&self, line: usize, message: impl Into<String>) -> MotionError {
        MotionError::Bvh {
            file: self.source.to_path_buf(),
            line,
            message: message.into(),
        }
    }

    fn parse(&self) -> Result<Bvh, MotionError> {
        let motion_line = self
            .lines
            .iter()
            .position(|l| l.trim().eq_ignore_ascii_case("MOTION"))
            .ok_or_else(|| self.error(self.lines.len().max(1), "no MOTION section"))?;
        let tokens = self.hierarchy_tokens(motion_line);
        let joints = self.parse_hierarchy(&tokens, motion_line + 1)?;
        let (frame_time, frames) = self.parse_motion(motion_line, &joints)?;
        Ok(Bvh {
            source: self.source.to_path_buf(),
            joints,
            frame_time,
            frames,
        })
    }

    /// Words before MOTION, with braces split off so "JOINT Hips{" still reads.
    fn hierarchy_tokens(&self, motion_line: usize) -> Vec<Token<'a>> {
        let mut tokens = Vec::new();
        for (index, line) in self.lines[..motion_line].iter().enumerate() {
            for word in line.split_whitespace() {
                let mut rest = word;
                while !rest.is_empty() {
                    let cut = rest.find(['{', '}']).unwrap_or(rest.len());
                    let (head, tail) = if cut == 0 {
                        rest.split_at(1)
                    } else {
                        rest.split_at(cut)
                    };
                    tokens.push(Token {
                        text: head,
                        line: index + 1,
                    });
                    rest = tail;
                }
            }
        }
        tokens
    }

    fn parse_hierarchy(
        &self,
        tokens: &[Token<'a>],
        motion_line: usize,
    ) -> Result<Vec<BvhJoint>, MotionError> {
        let mut cursor = Cursor {
            tokens,
            at: 0,
            end_line: motion_line,
        };
        let first = cursor
            .next()
            .ok_or_else(|| self.error(1, "empty file: expected HIERARCHY"))?;
        if !first.text.eq_ignore_ascii_case("HIERARCHY") {
            return Err(self.error(
                first.line,
                format!("expected HIERARCHY, found '{}'", first.text),
            ));
        }
        let mut joints = Vec::new();
        let mut channel_count = 0;
        while let Some(token) = cursor.next() {
            if token.text == "}" {
                return Err(self.error(token.line, "unbalanced braces: '}' closes no joint"));
            }
            if !token.text.eq_ignore_ascii_case("ROOT") {
                return Err(
                    self.error(token.line, format!("expected ROOT, found '{}'", token.text))
                );
            }
            self.parse_joint(&mut cursor, token, None, &mut joints, &mut channel_count)?;
        }
        if joints.is_empty() {
            return Err(self.error(first.line, "HIERARCHY has no ROOT joint"));
        }
        Ok(joints)
    }

    /// Reads a joint's name and `{ ... }` body (keyword already consumed), recursing into children.
    fn parse_joint(
        &self,
        cursor: &mut Cursor<'_, 'a>,
        keyword: Token<'a>,
        parent: Option<usize>,
        joints: &mut Vec<BvhJoint>,
        channel_count: &mut usize,
    ) -> Result<(), MotionError> {
        // The name is every word up to '{' on the keyword's line (names may hold spaces).
        let mut name_words = Vec::new();
        while let Some(t) = cursor.peek() {
            if t.line != keyword.line || t.text == "{" {
                break;
            }
            name_words.push(t.text);
            cursor.next();
        }
        if name_words.is_empty() {
            return Err(self.error(keyword.line, format!("{} without a name", keyword.text)));
        }
        self.expect_open(cursor, keyword.line)?;
        let index = joints.len();
        joints.push(BvhJoint {
            name: name_words.join(" "),
            parent,
            offset: DVec3::ZERO,
            channels: Vec::new(),
            first_channel: *channel_count,
            end_site: None,
        });
        let mut saw_offset = false;
        loop {
            let token = cursor.next().ok_or_else(|| {
                self.error(
                    cursor.end_line,
                    format!(
                        "unbalanced braces: joint '{}' is not closed",
                        joints[index].name
                    ),
                )
            })?;
            match token.text.to_ascii_uppercase().as_str() {
                "}" => break,
                "OFFSET" => {
                    joints[index].offset = self.read_vec3(cursor, token.line)?;
                    saw_offset = true;
                }
                "CHANNELS" => {
                    if !joints[index].channels.is_empty() {
                        return Err(self.error(token.line, "second CHANNELS line for one joint"));
                    }
                    let count_token = self.require(cursor, token.line, "a channel count")?;
                    let count: usize = count_token.text.parse().map_err(|_| {
                        self.error(
                            count_token.line,
                            format!("bad channel count '{}'", count_token.text),
                        )
                    })?;
                    for _ in 0..count {
                        let t = self.require(cursor, token.line, "a channel name")?;
                        let channel = Channel::from_token(t.text).ok_or_else(|| {
                            self.error(
                                t.line,
                                format!("unknown channel '{}' (CHANNELS says {count})", t.text),
                            )
                        })?;
                        joints[index].channels.push(channel);
                    }
                    *channel_count += count;
                }
                "JOINT" => {
                    let depth = std::iter::successors(Some(index), |&j| joints[j].parent).count();
                    if depth >= MAX_JOINT_DEPTH {
                        return Err(self.error(
                            token.line,
                            format!("joints nest deeper than {MAX_JOINT_DEPTH} levels"),
                        ));
                    }
                    self.parse_joint(cursor, token, Some(index), joints, channel_count)?
                }
                "END" => {
                    let site = self.require(cursor, token.line, "'Site' after 'End'")?;
                    if !site.text.eq_ignore_ascii_case("SITE") {
                        return Err(self.error(
                            site.line,
                            format!("expected 'End Site', found 'End {}'", site.text),
                        ));
                    }
                    self.expect_open(cursor, site.line)?;
                    let offset_token = self.require(cursor, site.line, "OFFSET in End Site")?;
                    if !offset_token.text.eq_ignore_ascii_case("OFFSET") {
                        return Err(self.error(
                            offset_token.line,
                            format!("expected OFFSET in End Site, found '{}'", offset_token.text),
                        ));
                    }
                    joints[index].end_site = Some(self.read_vec3(cursor, offset_token.line)?);
                    let close = self.require(cursor, offset_token.line, "'}' closing End Site")?;
                    if close.text != "}" {
                        return Err(self.error(
                            close.line,
                            format!("expected '}}' closing End Site, found '{}'", close.text),
                        ));
                    }
                }
                "ROOT" | "MOTION" | "HIERARCHY" => {
                    return Err(self.error(
                        token.line,
                        format!(
                            "unbalanced braces: '{}' inside joint '{}'",
                            token.text, joints[index].name
                        ),
                    ))
                }
                other => {
                    return Err(self.error(
                        token.line,
                        format!("unexpected '{other}' in joint '{}'", joints[index].name),
                    ))
                }
            }
        }
        if !saw_offset {
            return Err(self.error(
                keyword.line,
                format!("joint '{}' has no OFFSET", joints[index].name),
            ));
        }
        Ok(())
    }

    fn expect_open(&self, cursor: &mut Cursor<'_, 'a>, line: usize) -> Result<(), MotionError> {
        let t = self.require(cursor, line, "'{'")?;
        if t.text != "{" {
            return Err(self.error(t.line, format!("expected '{{', found '{}'", t.text)));
        }
        Ok(())
    }

    fn require(
        &self,
        cursor: &mut Cursor<'_, 'a>,
        line: usize,
        what: &str,
    ) -> Result<Token<'a>, MotionError> {
        cursor.next().ok_or_else(|| {
            self.error(
                line,
                format!("file ends before {what} (unbalanced braces?)"),
            )
        })
    }

    fn read_vec3(&self, cursor: &mut Cursor<'_, 'a>, line: usize) -> Result<DVec3, MotionError> {
        let mut v = [0.0; 3];
        for value in &mut v {
            let t = self.require(cursor, line, "an OFFSET value")?;
            *value = parse_number(t.text)
                .ok_or_else(|| self.error(t.line, format!("bad number '{}' in OFFSET", t.text)))?;
        }
        Ok(DVec3::from_array(v))
    }

    fn parse_motion(
        &self,
        motion_line: usize,
        joints: &[BvhJoint],
    ) -> Result<(f64, Vec<Vec<f64>>), MotionError> {
        let channels: usize = joints.iter().map(|j| j.channels.len()).sum();
        // Non-blank lines after MOTION, with their 1-based numbers.
        let mut lines = self.lines[motion_line + 1..]
            .iter()
            .enumerate()
            .map(|(i, l)| (motion_line + 2 + i, l.trim()))
            .filter(|(_, l)| !l.is_empty());
        let last_line = self.lines.len();

        let (frames_line, text) = lines
            .next()
            .ok_or_else(|| self.error(last_line, "MOTION without 'Frames:'"))?;
        let declared = header_value(text, "frames")
            .and_then(|v| v.parse::<usize>().ok())
            .ok_or_else(|| {
                self.error(
                    frames_line,
                    format!("expected 'Frames: <count>', found '{text}'"),
                )
            })?;
        let (time_line, text) = lines
            .next()
            .ok_or_else(|| self.error(last_line, "MOTION without 'Frame Time:'"))?;
        let frame_time = header_value(text, "frame time")
            .and_then(parse_number)
            .ok_or_else(|| {
                self.error(
                    time_line,
                    format!("expected 'Frame Time: <seconds>', found '{text}'"),
                )
            })?;
        if !(frame_time > 0.0 && frame_time.is_finite()) {
            return Err(self.error(
                time_line,
                format!("Frame Time must be positive, found {frame_time}"),
            ));
        }

        // The count is only a claim: never reserve more frames than there are lines left.
        let mut frames = Vec::with_capacity(declared.min(self.lines.len()));
        for (line, text) in lines {
            if frames.len() == declared {
                return Err(self.error(
                    line,
                    format!("more frame lines than the {declared} declared by 'Frames:'"),
                ));
            }
            let mut values = Vec::with_capacity(channels);
            for word in text.split_whitespace() {
                let v = parse_number(word).ok_or_else(|| {
                    self.error(
                        line,
                        format!("bad number '{word}' in frame {}", frames.len()),
                    )
                })?;
                values.push(v);
            }
            if values.len() != channels {
                return Err(self.error(
                    line,
                    format!(
                        "frame {} has {} values, the hierarchy declares {channels} channels",
                        frames.len(),
                        values.len()
                    ),
                ));
            }
            frames.push(values);
        }
        if frames.len() < declared {
            return Err(self.error(
                last_line,
                format!("'Frames: {declared}' but only {} frame lines", frames.len()),
            ));
        }
        Ok((frame_time, frames))
    }
}

struct Cursor<'t, 'a> {
    tokens: &'t [Token<'a>],
    at: usize,
    /// Line reported when the hierarchy ends early.
    end_line: usize,
}

impl<'a> Cursor<'_, 'a> {
    fn next(&mut self) -> Option<Token<'a>> {
        let t = self.tokens.get(self.at).copied();
        self.at += 1;
        t
    }
    fn peek(&self) -> Option<Token<'a>> {
        self.tokens.get(self.at).copied()
    }
}

/// The text after "<key>:" on a header line, matched case-insensitively and ignoring spacing.
fn header_value<'t>(line: &'t str, key: &str) -> Option<&'t str> {
    let (name, value) = line.split_once(':')?;
    let name: String = name.split_whitespace().collect::<Vec<_>>().join(" ");
    name.eq_ignore_ascii_case(key).then(|| value.trim())
}

/// A finite decimal number, exponent notation allowed; rejects "nan" and "inf".
fn parse_number(text: &str) -> Option<f64> {
    let v: f64 = text.parse().ok()?;
    v.is_finite().then_some(v)
}
