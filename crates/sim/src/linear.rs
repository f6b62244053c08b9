//! The pantograph as a linear system (state-space model, poles, frequency response).
