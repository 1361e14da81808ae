// The shared input of every central pattern generator (SpinalCpg, FreenoveCpg, MogliCpg):
// what the rest of the brain (neuromodulators, reflexes, navigation) asks of the rhythm
// in one control step.
#pragma once

namespace flocke {

struct CpgDrive {
  // + = turn left, - = turn right (body_conventions.h). Each CPG clips it to its own
  // limit (the reference's +-0.6; +-0.8 for the Mogli oscillator).
  float steer = 0.0f;
  // Arousal, 0..1: raises the amplitude (sine CPG) or the tonic drive (Mogli).
  float norepinephrine = 0.2f;
  // Multiplies the gait frequency; 1 = the CPG's configured frequency.
  float frequency_scale = 1.0f;
  // Multiplies the stride/amplitude (the Mogli drive keeps a 70 % autonomy floor).
  float amplitude_scale = 1.0f;
  // Caps how far the sine CPG's amplitude has matured, 0..1. The brain passes its
  // competence: a mature stride under a fallen gate's 90 % CPG weight topples the robot
  // again, so after a fall the gait starts small and matures with the competence.
  float maturity_limit = 1.0f;
  // Reflex inhibition of the output: 1 = none, 0 = legs held at the stand pose (the
  // rhythm itself keeps running, so it resumes in phase). The sine CPG shortens its
  // strides instead and keeps the steering difference, so at 0 it pivots on the spot.
  float inhibition = 1.0f;
  // Walk backwards: the sine and Freenove phases run the other way; Mogli lifts the foot
  // during the backward instead of the forward swing.
  bool reverse = false;
};

}  // namespace flocke
