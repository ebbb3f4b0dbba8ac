-- Drives `eant lsp` through Neovim's built-in client (headless), as an editor does: open a
-- genome file, wait for its diagnostics, ask for a hover, semantic tokens and formatting,
-- stop the client (shutdown, then exit) and record the server's exit status.
-- Reads EANT (the eant program), FILE (the genome) and OUT (the JSON written) from the
-- environment; Neovim 0.7 or later.
local out = { exit_code = vim.NIL }
local client_id = vim.lsp.start_client({
  cmd = { vim.env.EANT, "lsp" },
  name = "eant",
  root_dir = vim.fn.fnamemodify(vim.env.FILE, ":h"),
  on_exit = function(code, signal)
    out.exit_code = code
    out.signal = signal
  end,
})
vim.cmd("edit " .. vim.fn.fnameescape(vim.env.FILE))
local buf = vim.api.nvim_get_current_buf()
vim.lsp.buf_attach_client(buf, client_id)
out.attached = vim.wait(20000, function()
  return #vim.diagnostic.get(buf) > 0
end, 50)
out.diagnostics = {}
for _, d in ipairs(vim.diagnostic.get(buf)) do
  local code = d.code
  if code == nil and d.user_data and d.user_data.lsp then
    code = d.user_data.lsp.code
  end
  table.insert(out.diagnostics, { lnum = d.lnum, col = d.col, code = code, message = d.message })
end
local uri = vim.uri_from_bufnr(buf)
local function ask(method, params)
  local resp = vim.lsp.buf_request_sync(buf, method, params, 10000)
  local r = resp and resp[client_id]
  if r == nil then
    return { answered = false }
  end
  return { answered = true, result = r.result, error = r.err }
end
out.hover = ask("textDocument/hover", { textDocument = { uri = uri }, position = { line = 3, character = 3 } })
out.far = ask("textDocument/hover", { textDocument = { uri = uri }, position = { line = 999999, character = 999999 } })
out.tokens = ask("textDocument/semanticTokens/full", { textDocument = { uri = uri } })
out.formatting = ask("textDocument/formatting", {
  textDocument = { uri = uri },
  options = { tabSize = 2, insertSpaces = true },
})
local client = vim.lsp.get_client_by_id(client_id)
client.stop()
vim.wait(15000, function()
  return out.exit_code ~= vim.NIL
end, 50)
vim.fn.writefile({ vim.fn.json_encode(out) }, vim.env.OUT)
vim.cmd("qall!")
