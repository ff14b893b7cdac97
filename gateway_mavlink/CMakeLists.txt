# gateway_mavlink
