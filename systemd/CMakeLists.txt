# systemd unit files (shaketabled.service lands with the daemon, issue 7).
