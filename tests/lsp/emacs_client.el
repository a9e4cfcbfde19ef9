;;; A real client of `terminus lsp': Emacs's eglot (Emacs 28 with Debian 12's elpa-eglot),
;;; in batch, set up by TERMINUS_CONFIG (docs/EDITORS.md's settings, extracted by the test).
;;; Opens TERMINUS_DIAGRAM, waits for the server's diagnostics (flymake), hovers at the start
;;; of line TERMINUS_HOVER_LINE (1-based) and prints what it saw, one fact a line.
(package-initialize)
(require 'eglot)
(load (getenv "TERMINUS_CONFIG") nil t)
(find-file (getenv "TERMINUS_DIAGRAM"))
(run-hooks 'post-command-hook)  ; eglot-ensure connects from there, as after a command
(princ (format "mode %s\n" major-mode))
(unless (eglot-current-server) (princ "error: eglot did not connect\n") (kill-emacs 2))
(let ((deadline (+ (float-time) 20)))
  (while (and (< (float-time) deadline) (not (flymake-diagnostics)))
    (accept-process-output nil 0.05)))
(dolist (d (flymake-diagnostics))
  (save-excursion
    (goto-char (flymake-diagnostic-beg d))
    (princ (format "diagnostic line %d column %d length %d %s\n" (line-number-at-pos) (current-column)
                   (- (flymake-diagnostic-end d) (flymake-diagnostic-beg d)) (flymake-diagnostic-text d)))))
(goto-char (point-min))
(forward-line (1- (string-to-number (getenv "TERMINUS_HOVER_LINE"))))
(let ((hover (jsonrpc-request (eglot-current-server) :textDocument/hover (eglot--TextDocumentPositionParams))))
  (princ (format "hover %s\n" (replace-regexp-in-string "\n" " | " (plist-get (plist-get hover :contents) :value)))))
(eglot-shutdown (eglot-current-server))
(princ "stopped\n")
