# control: the rendering-time model, calibration and the controller.
