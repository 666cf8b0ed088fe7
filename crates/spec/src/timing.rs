//! Clock and timing: the clock period, the pipeline depth, the adder count and the span
//! queue between the decoder and the array.

use crate::{bits_for, Spec};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Clock {
    /// Clock period in nanoseconds (10 MHz = 100 ns, the rate of the chips of the era).
    pub period_ns: u32,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Pipeline stages from the adder array to the frame-buffer write (array, output, writer).
    pub pipeline_stages: u32,
    /// Shading adders in the array.
    pub adders: u32,
    /// Decoded spans that can wait for the array (the span queue between the decoder and
    /// the array), 1 to 64.
    pub span_queue: u32,
}

/// The number of pipeline stages the model implements (array, output stage, pixel writer).
pub const MODEL_PIPELINE_STAGES: u32 = 3;

impl Spec {
    /// Width of the span queue's level counter.
    pub fn span_queue_bits(&self) -> u32 {
        bits_for(u64::from(self.timing.span_queue))
    }
}
