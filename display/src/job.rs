//! A render into a display, one step at a time: rows, tiles, or progressive passes.

use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{Point, Size};
use embedded_graphics_core::primitives::Rectangle;
use snell_core::{Real, Renderer, Rgb, Sampler, SceneError, SpanState, Stats};

use crate::color::{DisplayColor, LinearRgb16};

/// The largest `levels` of [`Order::Progressive`]: blocks of at most 128 x 128 pixels.
const MAX_LEVELS: u8 = 7;

/// The order pixels are traced and sent in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    /// Row by row, top to bottom, in spans as long as the buffer (a whole row when it holds one).
    Rows,
    /// Tiles of `width x height`, left to right and top to bottom (edge tiles are clipped); the buffer
    /// must hold `width * height` pixels. Suits drivers that pay per window set.
    Tiles {
        /// Tile width in pixels (at least 1).
        width: u32,
        /// Tile height in pixels (at least 1).
        height: u32,
    },
    /// `levels + 1` passes over the image: the first traces one pixel per block of `2^levels` pixels
    /// square and fills the block with it; each later pass halves the block side and traces only the
    /// pixels the earlier passes did not, refining the picture in place. Every pixel is traced exactly
    /// once, and the final image is the same as [`Order::Rows`] gives. `levels` is at most 7.
    Progressive {
        /// Number of coarse passes before the full-resolution one (0 is [`Order::Rows`]).
        levels: u8,
    },
}

/// Where a render stands: the pass, the row and the next column to trace. Save it to stop a render and
/// give it to [`RenderJob::resume`] to go on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Cursor {
    /// Pass (always 0 but for [`Order::Progressive`]); equal to the number of passes when done.
    pub pass: u8,
    /// Top row of the next span, tile or block row.
    pub y: u32,
    /// Left column of the next pixel or tile.
    pub x: u32,
}

/// What [`RenderJob::step`] left to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// More steps to go.
    More,
    /// The image is complete.
    Done,
}

/// Why a [`RenderJob`] cannot be set up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JobError {
    /// The camera cannot produce rays for this size.
    Scene(SceneError),
    /// Zero tile size, or more than 7 progressive levels.
    BadOrder,
    /// A cursor outside the image or its passes.
    BadCursor,
}

impl core::fmt::Display for JobError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            JobError::Scene(e) => write!(f, "{e}"),
            JobError::BadOrder => {
                f.write_str("tiles must be at least 1x1 and progressive levels at most 7")
            }
            JobError::BadCursor => f.write_str("cursor lies outside the image or its passes"),
        }
    }
}

impl core::error::Error for JobError {}

/// Why a [`RenderJob::step`] failed; the job's cursor is unchanged, so the step can be retried.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DrawError<E> {
    /// The buffer is empty, or smaller than one tile.
    Buffer {
        /// Pixels it must hold.
        needed: usize,
    },
    /// The display failed.
    Display(E),
}

impl<E: core::fmt::Display> core::fmt::Display for DrawError<E> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            DrawError::Buffer { needed } => {
                write!(f, "the pixel buffer must hold at least {needed} pixels")
            }
            DrawError::Display(e) => write!(f, "display: {e}"),
        }
    }
}

impl<E: core::fmt::Debug + core::fmt::Display> core::error::Error for DrawError<E> {}

/// A `width x height` render of a [`Renderer`] into a display, in the given [`Order`], placed with its
/// top-left corner at an origin on the display.
///
/// Each [`RenderJob::step`] traces one span (rows, progressive passes) or one tile into the lent buffer
/// and sends it with `fill_contiguous`; nothing but the buffer holds pixels. The job keeps the
/// statistics of what it traced.
///
/// Pixels are sampled as the scene's antialiasing setting says ([`snell_core::Antialias`]). Adaptive
/// sampling keeps a row of corner samples and one pixel's grid ([`Sampler::scratch_len`]) at the start
/// of the buffer, so the buffer must hold that much more; lend the same buffer, untouched, to every
/// step, and the corners are shared between spans (a different buffer is noticed and its corners traced
/// anew). [`Order::Rows`] shares every corner; tiles and progressive passes trace the corners of each
/// span again, which costs rays but gives the same image.
#[derive(Clone, Debug)]
pub struct RenderJob<'r, 's, 'a, R, const RAYS: usize = 16, const MEDIA: usize = 8> {
    sampler: Sampler<'r, 's, 'a, R, RAYS, MEDIA>,
    /// What the scratch at the start of the buffer holds.
    state: SpanState,
    /// The address of the scratch the state describes (0: none yet).
    scratch_at: usize,
    width: u32,
    height: u32,
    origin: Point,
    order: Order,
    cursor: Cursor,
    stats: Stats,
}

impl<'r, 's, 'a, R: Real, const RAYS: usize, const MEDIA: usize>
    RenderJob<'r, 's, 'a, R, RAYS, MEDIA>
{
    /// A job from the start.
    ///
    /// # Errors
    /// [`JobError::Scene`] for a degenerate camera or empty image, [`JobError::BadOrder`] for a zero tile
    /// or too many progressive levels.
    pub fn new(
        renderer: &'r Renderer<'s, 'a, R, RAYS, MEDIA>,
        width: u32,
        height: u32,
        order: Order,
    ) -> Result<Self, JobError> {
        Self::resume(renderer, width, height, order, Cursor::default())
    }

    /// A job that goes on from `cursor` (from [`RenderJob::cursor`] of a job with the same renderer,
    /// size and order). The display must still show what the earlier steps drew.
    ///
    /// # Errors
    /// As for [`RenderJob::new`], and [`JobError::BadCursor`].
    pub fn resume(
        renderer: &'r Renderer<'s, 'a, R, RAYS, MEDIA>,
        width: u32,
        height: u32,
        order: Order,
        cursor: Cursor,
    ) -> Result<Self, JobError> {
        let sampler = renderer.sampler(width, height).map_err(JobError::Scene)?;
        match order {
            Order::Tiles { width: 0, .. } | Order::Tiles { height: 0, .. } => {
                return Err(JobError::BadOrder)
            }
            Order::Progressive { levels } if levels > MAX_LEVELS => return Err(JobError::BadOrder),
            _ => {}
        }
        let mut job = Self {
            sampler,
            state: SpanState::new(),
            scratch_at: 0,
            width,
            height,
            origin: Point::zero(),
            order,
            cursor,
            stats: Stats::default(),
        };
        if !job.cursor_valid() {
            return Err(JobError::BadCursor);
        }
        if cursor == Cursor::default() {
            job.cursor.x = job.row_start(0, 0);
        }
        job.skip_empty_rows();
        Ok(job)
    }

    /// Places the image's top-left corner at `origin` on the display (default: `(0, 0)`).
    pub fn with_origin(mut self, origin: Point) -> Self {
        self.origin = origin;
        self
    }

    /// Where the job stands.
    pub fn cursor(&self) -> Cursor {
        self.cursor
    }

    /// True when every pixel has been traced and sent.
    pub fn is_done(&self) -> bool {
        self.cursor.pass >= self.passes()
    }

    /// Statistics of the pixels traced by this job so far (`pixels` counts them).
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// Pixels in the image.
    pub fn total_pixels(&self) -> u64 {
        self.width as u64 * self.height as u64
    }

    fn passes(&self) -> u8 {
        match self.order {
            Order::Progressive { levels } => levels + 1,
            _ => 1,
        }
    }

    /// Block side of a progressive pass (1 for the other orders).
    fn side(&self, pass: u8) -> u32 {
        match self.order {
            Order::Progressive { levels } => 1 << (levels - pass.min(levels)),
            _ => 1,
        }
    }

    /// True when every block of row `y` in `pass` is new: in the first pass, and in rows that are odd
    /// multiples of the block side (the even ones hold blocks of the pass before at even columns).
    fn full_row(&self, pass: u8, y: u32) -> bool {
        pass == 0 || (y / self.side(pass)) % 2 == 1
    }

    /// The first column traced in row `y` of `pass`.
    fn row_start(&self, pass: u8, y: u32) -> u32 {
        if matches!(self.order, Order::Tiles { .. }) || self.full_row(pass, y) {
            0
        } else {
            self.side(pass)
        }
    }

    fn cursor_valid(&self) -> bool {
        let c = self.cursor;
        if c.pass >= self.passes() {
            return c.pass == self.passes() && c.x == 0 && c.y == 0;
        }
        match self.order {
            Order::Tiles { width, height } => {
                c.y < self.height
                    && c.x < self.width
                    && c.x.is_multiple_of(width)
                    && c.y.is_multiple_of(height)
            }
            _ => {
                let s = self.side(c.pass);
                let column_ok = if self.full_row(c.pass, c.y) {
                    c.x.is_multiple_of(s)
                } else {
                    c.x % (2 * s) == s
                };
                c.y < self.height && c.y.is_multiple_of(s) && column_ok
            }
        }
    }

    /// Runs every remaining step; returns the job's statistics.
    ///
    /// # Errors
    /// As for [`RenderJob::step`].
    pub fn run<D>(
        &mut self,
        target: &mut D,
        buffer: &mut [Rgb<R>],
    ) -> Result<Stats, DrawError<D::Error>>
    where
        D: DrawTarget,
        D::Color: DisplayColor,
    {
        while self.step(target, buffer)? == Step::More {}
        Ok(self.stats)
    }

    /// Traces and sends one span, block row or tile.
    ///
    /// # Errors
    /// [`DrawError::Buffer`] when `buffer` cannot hold one pixel (one tile for [`Order::Tiles`]);
    /// [`DrawError::Display`] when the display fails. The cursor does not move on an error.
    pub fn step<D>(
        &mut self,
        target: &mut D,
        buffer: &mut [Rgb<R>],
    ) -> Result<Step, DrawError<D::Error>>
    where
        D: DrawTarget,
        D::Color: DisplayColor,
    {
        if self.is_done() {
            return Ok(Step::Done);
        }
        match self.order {
            Order::Tiles { width, height } => self.tile(target, buffer, width, height)?,
            _ => self.span(target, buffer)?,
        }
        Ok(if self.is_done() {
            Step::Done
        } else {
            Step::More
        })
    }

    /// One tile at the cursor.
    fn tile<D>(
        &mut self,
        target: &mut D,
        buffer: &mut [Rgb<R>],
        tw: u32,
        th: u32,
    ) -> Result<(), DrawError<D::Error>>
    where
        D: DrawTarget,
        D::Color: DisplayColor,
    {
        let needed = (tw as usize)
            .saturating_mul(th as usize)
            .saturating_add(self.sampler.scratch_len());
        if buffer.len() < needed {
            return Err(DrawError::Buffer { needed });
        }
        let (scratch, buffer) = self.split(buffer);
        let Cursor { x, y, .. } = self.cursor;
        let w = tw.min(self.width - x);
        let h = th.min(self.height - y);
        let n = (w * h) as usize;
        let mut stats = self.stats;
        for (j, row) in buffer[..n].chunks_mut(w as usize).enumerate() {
            self.sampler
                .render_span(x, y + j as u32, row, scratch, &mut self.state, &mut stats)
                .map_err(|_| DrawError::Buffer { needed })?;
        }
        let o = self.origin + Point::new(x as i32, y as i32);
        let colors = buffer[..n].iter().enumerate().map(|(i, c)| {
            let (i, w) = (i as i32, w as i32);
            color_at::<D::Color, R>(*c, o.x + i % w, o.y + i / w)
        });
        target
            .fill_contiguous(&Rectangle::new(o, Size::new(w, h)), colors)
            .map_err(DrawError::Display)?;
        self.stats = stats;
        self.cursor.x += tw;
        if self.cursor.x >= self.width {
            self.cursor.x = 0;
            self.cursor.y += th;
            if self.cursor.y >= self.height {
                self.cursor = Cursor {
                    pass: 1,
                    x: 0,
                    y: 0,
                };
            }
        }
        Ok(())
    }

    /// Up to `buffer.len()` new pixels of the current row of a row-wise or progressive pass.
    fn span<D>(&mut self, target: &mut D, buffer: &mut [Rgb<R>]) -> Result<(), DrawError<D::Error>>
    where
        D: DrawTarget,
        D::Color: DisplayColor,
    {
        let needed = self.sampler.scratch_len() + 1;
        if buffer.len() < needed {
            return Err(DrawError::Buffer { needed });
        }
        let (scratch, buffer) = self.split(buffer);
        let Cursor { pass, x, y } = self.cursor;
        let s = self.side(pass);
        let full = self.full_row(pass, y);
        // Full rows trace every multiple of the side; the others only the odd multiples.
        let stride = if full { s } else { 2 * s };
        let remaining = (self.width - x).div_ceil(stride) as usize;
        let n = remaining.min(buffer.len());
        let mut stats = self.stats;
        let span = &mut buffer[..n];
        let sampled = if s == 1 && full {
            self.sampler
                .render_span(x, y, span, scratch, &mut self.state, &mut stats)
        } else {
            span.iter_mut().enumerate().try_for_each(|(i, px)| {
                let one = core::slice::from_mut(px);
                let xi = x + i as u32 * stride;
                self.sampler
                    .render_span(xi, y, one, scratch, &mut self.state, &mut stats)
            })
        };
        sampled.map_err(|_| DrawError::Buffer { needed })?;
        let bh = s.min(self.height - y);
        let o = self.origin + Point::new(x as i32, y as i32);
        if full {
            // One band: n blocks side by side, the last one clipped at the right edge.
            let bw = (n as u32 * s).min(self.width - x);
            let si = s as i32;
            let colors = (0..bh as i32).flat_map(|j| {
                let span = &*span;
                (0..bw as i32).map(move |i| {
                    color_at::<D::Color, R>(span[(i / si) as usize], o.x + i, o.y + j)
                })
            });
            target
                .fill_contiguous(&Rectangle::new(o, Size::new(bw, bh)), colors)
                .map_err(DrawError::Display)?;
        } else {
            for (i, c) in span.iter().enumerate() {
                let bx = x + i as u32 * stride;
                let bw = s.min(self.width - bx);
                let p = self.origin + Point::new(bx as i32, y as i32);
                let e = encode::<D::Color, R>(*c);
                let colors = (0..bh as i32)
                    .flat_map(|j| (0..bw as i32).map(move |i| D::Color::at(e, p.x + i, p.y + j)));
                target
                    .fill_contiguous(&Rectangle::new(p, Size::new(bw, bh)), colors)
                    .map_err(DrawError::Display)?;
            }
        }
        self.stats = stats;
        self.cursor.x = x + n as u32 * stride;
        self.skip_empty_rows();
        Ok(())
    }

    /// The sampler's scratch at the start of `buffer`, and the rest for pixels. A scratch other than the
    /// one the state describes makes the state start afresh.
    fn split<'b>(&mut self, buffer: &'b mut [Rgb<R>]) -> (&'b mut [Rgb<R>], &'b mut [Rgb<R>]) {
        let (scratch, rest) = buffer.split_at_mut(self.sampler.scratch_len());
        let at = scratch.as_ptr() as usize;
        if at != self.scratch_at {
            self.state = SpanState::new();
            self.scratch_at = at;
        }
        (scratch, rest)
    }

    /// Moves a row-wise or progressive cursor that has run off the right edge to the next row (or pass)
    /// with something to trace; a row can be empty when the image is narrower than a block.
    fn skip_empty_rows(&mut self) {
        if matches!(self.order, Order::Tiles { .. }) {
            return;
        }
        while !self.is_done() && self.cursor.x >= self.width {
            let Cursor { pass, y, .. } = self.cursor;
            let mut next = Cursor {
                pass,
                x: 0,
                y: y + self.side(pass),
            };
            if next.y >= self.height {
                next = Cursor {
                    pass: pass + 1,
                    x: 0,
                    y: 0,
                };
            }
            if next.pass < self.passes() {
                next.x = self.row_start(next.pass, next.y);
            }
            self.cursor = next;
        }
    }
}

#[inline]
fn encode<C: DisplayColor, R: Real>(c: Rgb<R>) -> C::Encoded {
    C::encode(LinearRgb16::from_rgb(c))
}

#[inline]
fn color_at<C: DisplayColor, R: Real>(c: Rgb<R>, x: i32, y: i32) -> C {
    C::at(encode::<C, R>(c), x, y)
}
