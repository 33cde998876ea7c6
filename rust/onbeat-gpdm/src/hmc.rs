pub struct SegmentSampler;
