depth_rate_hz: 7
