# Robot-side programs. For now: flocke-demo, a brain driven by synthetic sensors.
