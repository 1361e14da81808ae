// Izhikevich (2003) neuron parameters for each cell type of the brain.
#pragma once

namespace flocke {

// dv/dt = 0.04 v^2 + 5 v + 140 - u + I;  du/dt = a (b v - u);  v >= 30 -> v = c, u += d.
struct IzhikevichParams {
  float a = 0.02f;
  float b = 0.2f;
  float c = -65.0f;
  float d = 8.0f;
};

// The firing classes of Izhikevich 2003 that the brain's populations use.
inline constexpr IzhikevichParams kRegularSpiking{0.02f, 0.2f, -65.0f, 8.0f};
inline constexpr IzhikevichParams kIntrinsicallyBursting{0.02f, 0.2f, -55.0f, 4.0f};
inline constexpr IzhikevichParams kChattering{0.02f, 0.2f, -50.0f, 2.0f};
inline constexpr IzhikevichParams kFastSpiking{0.1f, 0.2f, -65.0f, 2.0f};
// Deep cerebellar nuclei: stronger recovery (b 0.25) gives rebound after inhibition.
inline constexpr IzhikevichParams kReboundBursting{0.03f, 0.25f, -52.0f, 0.0f};

inline constexpr float kSpikePeakMv = 30.0f;
// The network scales its summed input by this before integrating (reference §1, step 5),
// so a synaptic weight of 1 is a 10-unit current pulse.
inline constexpr float kInputCurrentScale = 10.0f;

}  // namespace flocke
