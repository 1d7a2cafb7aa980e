"""The HUBO FX-1 description: one model file, its frames and the names the suite shares."""
