//! The update rules: NaSch parallel update (and its slow-to-start variant, NaSch with corrected
//! brake words) and ASEP random-sequential update, on [`Ring`].

use crate::keystream::{correct, Keystream, BULK_MASKS, WORDS_PER_ROUND};
use crate::kinds::SlowRule;
use crate::zones::Zones;
use crate::{BrakeMasks, Isa, Ring, SlowStart};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// One NaSch time step, steps 1-2-3-4 of §2.2 for all vehicles in parallel, on the `isa` kernel.
///
/// Brake bits are drawn first, as one [`BrakeMasks::mask`] per block of 64 vehicles in vehicle
/// order, into `masks` (kept by the caller between steps); [`crate::reference`] draws the same
/// words in the same order, so both give the same trajectory. Drawing them apart from the update
/// keeps the branchy drawing out of the vectorised loop; on long rings the words come from a
/// [`Keystream`], the same words as `rng` would give, made 16 blocks at a time.
pub(crate) fn nasch_step(
    ring: &mut Ring,
    isa: Isa,
    vmax: u8,
    brake: &BrakeMasks,
    rng: &mut ChaCha8Rng,
    masks: &mut Vec<u64>,
) {
    let m = ring.gaps.len().div_ceil(64);
    draw_masks(brake, rng, isa, masks, m);
    crate::simd::step(isa, &mut ring.gaps, &mut ring.speeds, masks, vmax);
    ring.move_origin();
}

/// One slow-to-start (VDR) step on the `isa` kernel: NaSch's brake words at `p` into
/// `scratch[0]`, then their correction for the vehicles that can start (speed 0 now, at the start of the
/// step, and a gap of at least 1), as [`SlowStart`] documents; then steps 1–4 as NaSch.
pub(crate) fn vdr_step(
    ring: &mut Ring,
    isa: Isa,
    vmax: u8,
    slow: &SlowStart,
    rng: &mut ChaCha8Rng,
    scratch: &mut [Vec<u64>; 2],
) {
    let m = ring.gaps.len().div_ceil(64);
    let [masks, words] = scratch;
    draw_masks(&slow.brake, rng, isa, masks, m);
    if !slow.is_nasch() {
        let mut lanes = Vec::with_capacity(m);
        crate::simd::can_start(isa, &ring.gaps, &ring.speeds, &mut lanes);
        correct(slow, &lanes, isa, masks, rng, words);
    }
    crate::simd::step(isa, &mut ring.gaps, &mut ring.speeds, masks, vmax);
    ring.move_origin();
}

/// How a parallel step moves the vehicles: the road's `vmax`, the brake draw (NaSch's when
/// `p0 = p`), the zones that change anything and the slow vehicles (their rule and which they
/// are, one word per block).
pub(crate) struct Rule<'a> {
    pub vmax: u8,
    pub slow: &'a SlowStart,
    pub zones: Option<&'a mut Zones>,
    pub kinds: Option<(&'a SlowRule, &'a [u64])>,
}

/// Scratch space of [`nasch_step_ahead`], kept by the caller between steps.
#[derive(Clone, Debug, Default)]
pub(crate) struct Ahead {
    /// This step's masks (drawn during the previous step when `ready`).
    masks: Vec<u64>,
    /// The next step's masks, then its random words (as in [`draw_masks`]).
    next: Vec<u64>,
    ready: bool,
    /// Slow-to-start: the vehicles that can start, one word per block, written by the
    /// previous step's kernel when `starters_ready`.
    starters: Vec<u64>,
    starters_ready: bool,
}

/// [`nasch_step`] (or [`vdr_step`]: `slow` is NaSch's draw when `p0 = p`) that, when
/// `another` step follows and `p` needs the long draw, decides the
/// next step's masks inside this step's update: they do not depend on the ring, and deciding
/// them is a serial chain of scalar loads and ANDs that can run on the scalar ports while the
/// vector units update the ring. The next step's words are made before the update. Same masks
/// from the same words in the same order, so the same trajectory as [`nasch_step`]; `rng` is
/// one step's words ahead of it until the last step (`another == false`), where they meet.
/// The rule's zones correct their vehicles' brake bits after the slow-to-start correction, and
/// cap their speeds, before the update ([`Zones::before_step`]); then its slow vehicles theirs
/// ([`SlowRule::before_step`]).
pub(crate) fn nasch_step_ahead(
    ring: &mut Ring,
    isa: Isa,
    rule: Rule<'_>,
    rng: &mut ChaCha8Rng,
    ahead: &mut Ahead,
    another: bool,
) {
    let Rule {
        vmax,
        slow,
        zones,
        kinds,
    } = rule;
    let m = ring.gaps.len().div_ceil(64);
    let brake = &slow.brake;
    if !ahead.ready {
        draw_masks(brake, rng, isa, &mut ahead.masks, m);
    }
    ahead.ready = false;
    // `rng` is now just past this step's NaSch words: the slow-to-start correction comes next
    // (none for NaSch), and the next step's words after it.
    let slow_start = !slow.is_nasch();
    if slow_start {
        if !ahead.starters_ready {
            ahead.starters.clear();
            crate::simd::can_start(isa, &ring.gaps, &ring.speeds, &mut ahead.starters);
        }
        correct(
            slow,
            &ahead.starters,
            isa,
            &mut ahead.masks,
            rng,
            &mut ahead.next,
        );
    }
    if let Some(z) = zones {
        let starters = slow_start.then_some(&ahead.starters[..]);
        z.before_step(ring, isa, &mut ahead.masks, starters, rng);
    }
    if let Some((kinds, members)) = kinds {
        let starters = slow_start.then_some(&ahead.starters[..]);
        let scratch = (&mut ahead.masks[..], &mut ahead.next);
        kinds.before_step(ring, isa, scratch, (members, starters), rng);
    }
    // The kernel finds the next step's vehicles that can start while each block is in L1.
    ahead.starters_ready = slow_start && another;
    let starters = Some(&mut ahead.starters[..]).filter(|_| ahead.starters_ready);
    if !(another && brake.is_long() && m >= BULK_MASKS) {
        let (gaps, speeds) = (&mut ring.gaps, &mut ring.speeds);
        crate::simd::step_with(isa, gaps, speeds, &ahead.masks, vmax, &mut || {}, starters);
        ring.move_origin();
        return;
    }
    let mut stream = Keystream::at(rng, isa);
    ahead.next.clear();
    ahead.next.resize(m, 0);
    // 7.34 words per mask on average: this is short only rarely, and then `decide` makes more.
    stream.extend(&mut ahead.next, m * 15 / 2 + 64);
    let (mut done, mut used) = (0, 0);
    {
        let (next, words) = ahead.next.split_at_mut(m);
        let mut beside = || {
            if done < m {
                if let Some((mask, n)) = brake.long_mask(&words[used..]) {
                    next[done] = mask;
                    done += 1;
                    used += n;
                }
            }
        };
        crate::simd::step_with(
            isa,
            &mut ring.gaps,
            &mut ring.speeds,
            &ahead.masks,
            vmax,
            &mut beside,
            starters,
        );
    }
    ring.move_origin();
    // The masks of the partial last block, and any the words did not reach.
    let used = decide(brake, &mut stream, &mut ahead.next, m, done, used);
    stream.advance(rng, used);
    ahead.next.truncate(m);
    std::mem::swap(&mut ahead.masks, &mut ahead.next);
    ahead.ready = true;
}

/// Decides masks `done..m` of `buf` (masks first, then the random words after them, of which
/// `used` are taken), making more words from `stream` while they run short; returns the words
/// used in all.
fn decide(
    brake: &BrakeMasks,
    stream: &mut Keystream,
    buf: &mut Vec<u64>,
    m: usize,
    mut done: usize,
    mut used: usize,
) -> usize {
    while done < m {
        let (out, words) = buf.split_at_mut(m);
        let (d, u) = brake.fill_from_words(&words[used..], &mut out[done..]);
        done += d;
        used += u;
        if done < m {
            stream.extend(buf, WORDS_PER_ROUND);
        }
    }
    used
}

/// `m` brake masks into `masks` (cleared first), in order, exactly as `m` calls of
/// [`BrakeMasks::mask`] on `rng` would give them; from [`BULK_MASKS`] masks on the words come
/// from a [`Keystream`] and `rng` is moved on past the words used.
pub(crate) fn draw_masks(
    brake: &BrakeMasks,
    rng: &mut ChaCha8Rng,
    isa: Isa,
    masks: &mut Vec<u64>,
    m: usize,
) {
    masks.clear();
    masks.resize(m, 0);
    if m >= BULK_MASKS {
        // The random words go into `masks` after the masks themselves, so their buffer lives
        // as long as the caller's scratch space (a fresh one per step would cost page faults
        // on long rings).
        let mut stream = Keystream::at(rng, isa);
        let used = decide(brake, &mut stream, masks, m, 0, 0);
        stream.advance(rng, used);
        masks.truncate(m);
    } else {
        brake.fill(rng, masks);
    }
}

/// One ASEP time unit: `N` times, a vehicle picked uniformly at random hops one site if the site
/// ahead is empty (§2.1). Returns the number of hops. Afterwards `speeds` holds the effective
/// speed, 1 if the site ahead is empty and 0 if the vehicle is blocked (jammed).
pub(crate) fn asep_time_unit(ring: &mut Ring, rng: &mut impl Rng) -> u64 {
    let n = ring.gaps.len() as u32;
    let mut hops = 0;
    for _ in 0..n {
        let i = rng.random_range(0..n) as usize;
        if ring.gaps[i] > 0 {
            ring.gaps[i] -= 1;
            let behind = if i == 0 { n as usize - 1 } else { i - 1 };
            ring.gaps[behind] += 1;
            hops += 1;
            if i == 0 {
                ring.origin = (ring.origin + 1) % ring.length;
            }
        }
    }
    for (s, &g) in ring.speeds.iter_mut().zip(&ring.gaps) {
        *s = (g > 0) as u8;
    }
    hops
}

// The steps and draws of the types these functions work on, beside the functions: the types'
// own files then need nothing from here.
impl Ring {
    /// One NaSch time step (steps 1-2-3-4 of §2.2), brake bits drawn from `rng` by `brake`,
    /// on the best kernel this CPU has ([`Isa::detect`]). `masks` is scratch space for
    /// the brake bits, reused between steps.
    pub fn step_nasch(
        &mut self,
        vmax: u8,
        brake: &BrakeMasks,
        rng: &mut rand_chacha::ChaCha8Rng,
        masks: &mut Vec<u64>,
    ) {
        self.step_nasch_on(Isa::detect(), vmax, brake, rng, masks)
    }

    /// [`Ring::step_nasch`] on the kernel for `isa` (the portable one if the CPU lacks `isa`).
    /// Every kernel gives the same trajectory.
    pub fn step_nasch_on(
        &mut self,
        isa: Isa,
        vmax: u8,
        brake: &BrakeMasks,
        rng: &mut rand_chacha::ChaCha8Rng,
        masks: &mut Vec<u64>,
    ) {
        nasch_step(self, isa, vmax, brake, rng, masks)
    }

    /// One slow-to-start (VDR) time step on the kernel for `isa`: NaSch, but a vehicle at rest
    /// at the start of the step brakes with `p0` ([`SlowStart`] says which random words
    /// decide what). `masks` is scratch space for the two kinds of brake word.
    pub fn step_vdr_on(
        &mut self,
        isa: Isa,
        vmax: u8,
        slow: &SlowStart,
        rng: &mut rand_chacha::ChaCha8Rng,
        masks: &mut [Vec<u64>; 2],
    ) {
        vdr_step(self, isa, vmax, slow, rng, masks)
    }

    /// One ASEP time unit (`N` random-sequential picks); returns the number of hops.
    pub fn step_asep(&mut self, rng: &mut impl rand::Rng) -> u64 {
        asep_time_unit(self, rng)
    }
}

impl BrakeMasks {
    /// `m` masks into `masks` (cleared first) as one NaSch step of `64 m` vehicles on the `isa`
    /// kernel draws them: the same masks as `m` calls of [`BrakeMasks::mask`], long runs from
    /// the vectorised keystream, `rng` moved on past the words used. The engine's own draw,
    /// public so that the bench can time it apart from the update.
    pub fn draw_step(&self, rng: &mut ChaCha8Rng, isa: Isa, masks: &mut Vec<u64>, m: usize) {
        draw_masks(self, rng, isa, masks, m);
    }
}

/// A road's NaSch or slow-to-start steps one after another, with its zones: the look-ahead
/// scratch of [`nasch_step_ahead`] and the [`Zones`], made from the ring of the first step
/// (the zones follow their vehicles from there). A run and a space–time diagram step alike.
pub(crate) struct ZonedSteps<'a> {
    zones: &'a [crate::Zone],
    vmax: u32,
    p: f64,
    slow: &'a SlowStart,
    ahead: Ahead,
    running: Option<Option<Zones>>,
}

impl<'a> ZonedSteps<'a> {
    /// Steps of a road of largest speed `vmax` and braking `p` (the brake draw `slow`).
    pub fn new(zones: &'a [crate::Zone], vmax: u32, p: f64, slow: &'a SlowStart) -> Self {
        ZonedSteps {
            zones,
            vmax,
            p,
            slow,
            ahead: Ahead::default(),
            running: None,
        }
    }

    /// One step on kernel `isa`; `another` as for [`nasch_step_ahead`].
    pub fn step(&mut self, ring: &mut Ring, isa: Isa, rng: &mut ChaCha8Rng, another: bool) {
        self.step_kinds(ring, isa, rng, another, None)
    }

    /// [`ZonedSteps::step`] with slow vehicles: their rule and which they are.
    pub fn step_kinds(
        &mut self,
        ring: &mut Ring,
        isa: Isa,
        rng: &mut ChaCha8Rng,
        another: bool,
        kinds: Option<(&SlowRule, &[u64])>,
    ) {
        let (zones, vmax, p) = (self.zones, self.vmax, self.p);
        let mut running = self
            .running
            .get_or_insert_with(|| Zones::new(zones, vmax, p, ring))
            .as_mut();
        let rule = Rule {
            vmax: vmax as u8,
            slow: self.slow,
            zones: running.as_deref_mut(),
            kinds,
        };
        nasch_step_ahead(ring, isa, rule, rng, &mut self.ahead, another);
        if let Some(z) = running {
            z.after_step(ring);
        }
    }
}
