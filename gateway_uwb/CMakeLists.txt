# gateway_uwb
