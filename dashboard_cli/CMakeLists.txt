# dashboard_cli
