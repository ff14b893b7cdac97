# localizer_service
